// SPDX-License-Identifier: LGPL-2.1-or-later
// The process-wide volume cache (see volume_cache.h).
#include "render/volume_cache.h"

#include <map>
#include <mutex>
#include <sstream>

namespace balance {

namespace {

struct Slot {
  std::mutex load_lock;  // held while the volume of this key is loaded
  std::weak_ptr<const Volume> volume;
};

struct Registry {
  std::mutex lock;  // guards slots and the counters
  std::map<std::string, std::shared_ptr<Slot>> slots;
  size_t loads = 0, hits = 0;
};

Registry &registry() {
  static Registry *r = new Registry;  // never destroyed: used until exit
  return *r;
}

}  // namespace

std::shared_ptr<const Volume> VolumeCache::get(const std::string &key, const Loader &load) {
  Registry &r = registry();
  std::shared_ptr<Slot> slot;
  {
    std::lock_guard<std::mutex> guard(r.lock);
    // Forget the slots of freed volumes (nobody loads them right now).
    for (auto it = r.slots.begin(); it != r.slots.end();) {
      if (it->first != key && it->second.use_count() == 1 && it->second->volume.expired())
        it = r.slots.erase(it);
      else
        ++it;
    }
    std::shared_ptr<Slot> &s = r.slots[key];
    if (!s) s = std::make_shared<Slot>();
    slot = s;
  }
  std::lock_guard<std::mutex> loading(slot->load_lock);
  if (std::shared_ptr<const Volume> v = slot->volume.lock()) {
    std::lock_guard<std::mutex> guard(r.lock);
    ++r.hits;
    return v;
  }
  auto v = std::make_shared<const Volume>(load());
  slot->volume = v;
  std::lock_guard<std::mutex> guard(r.lock);
  ++r.loads;
  return v;
}

std::string VolumeCache::file_key(const std::string &path, const RawParams &raw) {
  std::ostringstream key;
  key << "file:" << path;
  if (raw.has_dims())
    key << "|raw:" << raw.nx << 'x' << raw.ny << 'x' << raw.nz << ':' << voxel_type_name(raw.type) << ':'
        << raw.big_endian << ':' << raw.header_skip << ':' << raw.spacing.x << ',' << raw.spacing.y << ','
        << raw.spacing.z;
  return key.str();
}

std::string VolumeCache::dataset_key(const std::string &name, int size) {
  return "dataset:" + name + ":" + std::to_string(size);
}

VolumeCache::Stats VolumeCache::stats() {
  Registry &r = registry();
  std::lock_guard<std::mutex> guard(r.lock);
  Stats st;
  st.loads = r.loads;
  st.hits = r.hits;
  for (const auto &kv : r.slots) {
    if (std::shared_ptr<const Volume> v = kv.second->volume.lock()) {
      ++st.live;
      st.live_bytes += v->data.size() * sizeof(float);
    }
  }
  return st;
}

}  // namespace balance
