// SPDX-License-Identifier: LGPL-2.1-or-later
// The volume and transfer function cache of volraysrc (see scene_cache.h).
#include "render/scene_cache.h"

#include <algorithm>
#include <utility>

#include "render/io/datasets.h"
#include "render/volume_cache.h"

namespace balance {

std::string auto_transfer_function(const SceneSettings &s) {
  return s.location.empty() ? dataset_default_tf(s.dataset) : dataset_default_tf("");
}

TransferFunction resolve_transfer_function(const SceneSettings &s) {
  const std::string &name = s.transfer_function;
  if (name.empty() || name == "auto") return tf_preset(auto_transfer_function(s));
  const auto presets = tf_preset_names();
  if (std::find(presets.begin(), presets.end(), name) != presets.end()) return tf_preset(name);
  return tf_load(name);
}

SceneCache::SceneCache(std::vector<std::string> series) : series_(std::move(series)) {
  if (series_.empty()) throw VolumeError("a scene needs at least one volume");
}

std::vector<std::string> SceneCache::series_of(const SceneSettings &s) {
  if (s.location.empty()) return {"dataset:" + s.dataset};
  return expand_series(s.location);
}

const Volume &SceneCache::volume(const SceneSettings &s, int &t) {
  t = std::clamp(t, 0, static_cast<int>(series_.size()) - 1);
  auto it = volumes_.find(t);
  if (it != volumes_.end()) return *it->second;
  std::shared_ptr<const Volume> v;
  if (s.location.empty())
    v = VolumeCache::get(VolumeCache::dataset_key(s.dataset, s.dataset_size),
                         [&] { return make_dataset(s.dataset, s.dataset_size); });
  else
    v = VolumeCache::get(VolumeCache::file_key(series_[t], s.raw), [&] { return load_volume(series_[t], s.raw); });
  ++loads_;
  if (!have_series_window_) {
    series_window_low_ = v->window_low;
    series_window_high_ = v->window_high;
    have_series_window_ = true;
  }
  while (volumes_.size() >= kMaxLoadedSteps) {
    auto victim = volumes_.begin();
    if (victim->first == uploaded_step_ && volumes_.size() > 1) ++victim;
    volumes_.erase(victim);
  }
  return *volumes_.emplace(t, std::move(v)).first->second;
}

Scene SceneCache::prepare(const SceneSettings &s, SceneTarget &target) {
  int t = s.timestep;
  volume(s, t);
  if (t != uploaded_step_) {
    target.set_volume(volumes_.at(t));
    uploaded_step_ = t;
  }
  // "auto" means another preset when the dataset changes: the key holds both.
  const std::string tf_key = s.transfer_function + "|" + auto_transfer_function(s);
  if (tf_key != uploaded_tf_) {
    target.set_transfer_function(resolve_transfer_function(s));
    uploaded_tf_ = tf_key;
  }
  Scene scene;
  scene.camera = s.camera;
  scene.features = s.features;
  scene.clip_lo = s.clip_lo;
  scene.clip_hi = s.clip_hi;
  const bool user_window = s.window_min < s.window_max;
  scene.window_low = user_window ? static_cast<float>(s.window_min) : series_window_low_;
  scene.window_high = user_window ? static_cast<float>(s.window_max) : series_window_high_;
  scene.step_voxels = s.step;
  scene.background = glm::vec3(((s.background >> 16) & 0xff) / 255.0f, ((s.background >> 8) & 0xff) / 255.0f,
                               (s.background & 0xff) / 255.0f);
  return scene;
}

}  // namespace balance
