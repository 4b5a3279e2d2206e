// SPDX-License-Identifier: LGPL-2.1-or-later
// The volumes and the transfer function behind volraysrc's frames, and the Scene
// a frame request asks for.  Plain C++ (no GStreamer, no GL): the renderer is
// reached through SceneTarget, so the caching is testable without a GL context.
//
// A time series loads lazily: a step is read on first use and a few steps stay
// loaded for scrubbing back and forth, never evicting the step the renderer
// holds.  Every step is shown through the first loaded step's automatic window,
// so a colour means the same value in every step without scanning the whole
// series up front.  Volume and transfer function go to the renderer only when a
// request asks for another step or another transfer function.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "render/io/transfer_function.h"
#include "render/io/volume.h"
#include "render/scene.h"

namespace balance {

// What the user settings say about the scene.  volraysrc derives its settings
// from this and sets the defaults of its properties.
struct SceneSettings {
  std::string location;  // volume file or %d series; empty: the built-in dataset
  std::string dataset;   // built-in dataset (make_dataset) when location is empty
  int dataset_size = 0;
  RawParams raw;                              // how to read a headerless file
  int timestep = 0;                           // clamped to the series
  double window_min = 0.0, window_max = 0.0;  // min >= max: the series' automatic window
  std::string transfer_function;              // preset, control point file, or "auto" / empty
  RenderFeatures features;
  glm::vec3 clip_lo{0.0f}, clip_hi{1.0f};
  double step = 0.0;  // reference ray step in voxel lengths
  OrbitCamera camera;
  uint32_t background = 0;  // 0xRRGGBB
};

// Where SceneCache::prepare() uploads what a frame needs: the renderer (GL
// context current) in volraysrc, a recorder in the unit test.
class SceneTarget {
 public:
  virtual ~SceneTarget() = default;
  // The volume of the step to show; shared with the other caches of the
  // process (render/volume_cache.h), so a target can share its upload too.
  virtual void set_volume(const std::shared_ptr<const Volume> &volume) = 0;
  virtual void set_transfer_function(const TransferFunction &tf) = 0;
};

// The preset "auto" stands for: the built-in dataset's own, or the one for files.
std::string auto_transfer_function(const SceneSettings &s);
// The transfer function the settings name: "auto" (or empty), a preset, or else
// a control point file.  Throws TransferFunctionError.
TransferFunction resolve_transfer_function(const SceneSettings &s);

class SceneCache {
 public:
  static constexpr size_t kMaxLoadedSteps = 4;

  // `series`: the files of the time series in order (one file for a single
  // volume, "dataset:<name>" for the built-in dataset); not empty.
  explicit SceneCache(std::vector<std::string> series);
  // The series the settings name: the expanded location (expand_series, which
  // throws VolumeError when no file matches), or the built-in dataset.
  static std::vector<std::string> series_of(const SceneSettings &s);

  // The volume of time step `t`, clamped to the series (`t` becomes the step
  // used), loaded on first use.  Throws VolumeError.
  const Volume &volume(const SceneSettings &s, int &t);

  // The Scene of a frame request.  First uploads the step and the transfer
  // function the settings ask for to `target`, when it does not hold them yet.
  // Throws VolumeError and TransferFunctionError (nothing is marked uploaded then).
  Scene prepare(const SceneSettings &s, SceneTarget &target);

  size_t series_length() const { return series_.size(); }
  size_t loaded_steps() const { return volumes_.size(); }
  bool is_loaded(int t) const { return volumes_.count(t) != 0; }
  // Volumes this cache took in so far (read, built, or shared by another cache).
  size_t loads() const { return loads_; }
  int uploaded_step() const { return uploaded_step_; }  // -1: none yet

 private:
  std::vector<std::string> series_;
  // The loaded steps, at most kMaxLoadedSteps, shared with the other caches
  // of the process through VolumeCache (render/volume_cache.h).
  std::map<int, std::shared_ptr<const Volume>> volumes_;
  size_t loads_ = 0;
  bool have_series_window_ = false;
  float series_window_low_ = 0.0f, series_window_high_ = 1.0f;
  int uploaded_step_ = -1;
  std::string uploaded_tf_;  // key of the uploaded TF (see prepare()), empty: none
};

}  // namespace balance
