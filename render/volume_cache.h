// SPDX-License-Identifier: LGPL-2.1-or-later
// The process-wide cache of loaded volumes: every SceneCache (one per volraysrc)
// takes its volumes from here, so sessions showing the same file or built-in
// dataset share one copy in memory.  Entries are weak: a volume lives while a
// SceneCache holds it and is freed with the last holder; the next request for
// it loads it again.  Thread safe; two threads asking for the same volume at
// once wait for one load, loads of different volumes run concurrently.
//
// The key is what identifies the voxels: the file name and how a headerless
// file is read, or the built-in dataset and its size.  A file changed on disk
// while a session holds it is not read again until the last holder lets go.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "render/io/volume.h"

namespace balance {

class VolumeCache {
 public:
  using Loader = std::function<Volume()>;

  // The volume of `key`: shared when loaded already, else made by `load`
  // (whose exceptions pass through; nothing is cached then).
  static std::shared_ptr<const Volume> get(const std::string &key, const Loader &load);

  // The key of a file read with `raw`, and of a built-in dataset.
  static std::string file_key(const std::string &path, const RawParams &raw);
  static std::string dataset_key(const std::string &name, int size);

  struct Stats {
    size_t live = 0;        // volumes held by someone now
    size_t live_bytes = 0;  // their voxel bytes
    size_t loads = 0;       // volumes read or built since the start of the process
    size_t hits = 0;        // requests answered from the cache
  };
  static Stats stats();
};

}  // namespace balance
