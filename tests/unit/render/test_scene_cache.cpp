// SPDX-License-Identifier: LGPL-2.1-or-later
// SceneCache (render/scene_cache.h): which volume and transfer function a frame
// needs, and when they go to the renderer.  A recorder stands in for the
// renderer, so no GL context is needed; volumes are small raw files or datasets.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../io/io_test_util.h"
#include "render/scene_cache.h"

using balance::Scene;
using balance::SceneCache;
using balance::SceneSettings;
using balance::TransferFunction;
using balance::TransferFunctionError;
using balance::Volume;
using balance::VoxelType;
using iotest::Bytes;

namespace {

// Counts the uploads and remembers what was uploaded last.
struct Recorder : balance::SceneTarget {
  int volume_uploads = 0, tf_uploads = 0;
  std::string volume_source, tf_name;
  void set_volume(const std::shared_ptr<const Volume> &v) override {
    ++volume_uploads;
    volume_source = v->source;
  }
  void set_transfer_function(const TransferFunction &tf) override {
    ++tf_uploads;
    tf_name = tf.name;
  }
};

// A series vol_0.raw .. vol_{n-1}.raw of 2x2x2 u8 volumes; step i holds the
// values 0..7 scaled by i + 1, so every step has a different automatic window.
SceneSettings write_series(const iotest::TempDir &tmp, int n) {
  for (int i = 0; i < n; ++i) {
    Bytes b;
    for (int v = 0; v < 8; ++v) b.push_back(static_cast<uint8_t>(v * 10 * (i + 1)));
    iotest::write_file(tmp.file("vol_" + std::to_string(i) + ".raw"), b);
  }
  SceneSettings s;
  s.location = tmp.file("vol_%d.raw");
  s.raw.nx = s.raw.ny = s.raw.nz = 2;
  s.raw.type = VoxelType::u8;
  s.transfer_function = "auto";
  return s;
}

SceneSettings dataset(const std::string &name) {
  SceneSettings s;
  s.dataset = name;
  s.dataset_size = 8;
  s.transfer_function = "auto";
  return s;
}

}  // namespace

TEST(SceneCache, StepIsLoadedOnce) {
  iotest::TempDir tmp;
  SceneSettings s = write_series(tmp, 3);
  SceneCache cache(SceneCache::series_of(s));
  ASSERT_EQ(cache.series_length(), 3u);
  int t = 1;
  const Volume *first = &cache.volume(s, t);
  EXPECT_EQ(cache.loads(), 1u);
  // Rewriting the file does not matter: the loaded step is what is shown.
  iotest::write_file(tmp.file("vol_1.raw"), Bytes(8, 255));
  t = 1;
  const Volume *again = &cache.volume(s, t);
  EXPECT_EQ(again, first);
  EXPECT_EQ(again->max_value, 140.0f);
  EXPECT_EQ(cache.loads(), 1u);

  Recorder r;
  s.timestep = 1;
  cache.prepare(s, r);
  cache.prepare(s, r);
  EXPECT_EQ(r.volume_uploads, 1);
  EXPECT_EQ(cache.uploaded_step(), 1);
  EXPECT_EQ(cache.loads(), 1u);
}

TEST(SceneCache, TimeStepIsClamped) {
  iotest::TempDir tmp;
  SceneSettings s = write_series(tmp, 3);
  SceneCache cache(SceneCache::series_of(s));
  int t = 99;
  EXPECT_EQ(cache.volume(s, t).source, tmp.file("vol_2.raw"));
  EXPECT_EQ(t, 2);
  t = -4;
  cache.volume(s, t);
  EXPECT_EQ(t, 0);
}

TEST(SceneCache, EvictionKeepsTheUploadedStep) {
  iotest::TempDir tmp;
  SceneSettings s = write_series(tmp, 7);
  SceneCache cache(SceneCache::series_of(s));
  Recorder r;
  s.timestep = 0;
  cache.prepare(s, r);
  for (int step = 1; step < 4; ++step) {
    int t = step;
    cache.volume(s, t);
  }
  EXPECT_EQ(cache.loaded_steps(), SceneCache::kMaxLoadedSteps);
  // Full: the oldest step that is not on the renderer makes room.
  int t = 4;
  cache.volume(s, t);
  EXPECT_EQ(cache.loaded_steps(), SceneCache::kMaxLoadedSteps);
  EXPECT_TRUE(cache.is_loaded(0));
  EXPECT_FALSE(cache.is_loaded(1));
  t = 5;
  cache.volume(s, t);
  EXPECT_TRUE(cache.is_loaded(0));
  EXPECT_FALSE(cache.is_loaded(2));
  EXPECT_EQ(cache.loads(), 6u);

  // Showing step 0 again needs neither a load nor an upload.
  cache.prepare(s, r);
  EXPECT_EQ(r.volume_uploads, 1);
  EXPECT_EQ(cache.loads(), 6u);

  // Once step 5 is uploaded, step 0 may go.
  s.timestep = 5;
  cache.prepare(s, r);
  EXPECT_EQ(r.volume_uploads, 2);
  EXPECT_EQ(r.volume_source, tmp.file("vol_5.raw"));
  t = 6;
  cache.volume(s, t);
  EXPECT_FALSE(cache.is_loaded(0));
  EXPECT_TRUE(cache.is_loaded(5));
}

TEST(SceneCache, WindowOfTheFirstLoadedStepIsReused) {
  iotest::TempDir tmp;
  SceneSettings s = write_series(tmp, 3);
  SceneCache cache(SceneCache::series_of(s));
  Recorder r;
  s.timestep = 1;
  int t = 1;
  const Volume &v1 = cache.volume(s, t);
  const float low = v1.window_low, high = v1.window_high;
  const Scene first = cache.prepare(s, r);
  EXPECT_EQ(first.window_low, low);
  EXPECT_EQ(first.window_high, high);

  s.timestep = 2;
  t = 2;
  ASSERT_NE(cache.volume(s, t).window_high, high);  // the step's own window differs
  const Scene later = cache.prepare(s, r);
  EXPECT_EQ(later.window_low, low);
  EXPECT_EQ(later.window_high, high);

  // A user window (min < max) replaces it.
  s.window_min = 3.0;
  s.window_max = 9.0;
  const Scene user = cache.prepare(s, r);
  EXPECT_EQ(user.window_low, 3.0f);
  EXPECT_EQ(user.window_high, 9.0f);
  s.window_min = s.window_max = 5.0;
  EXPECT_EQ(cache.prepare(s, r).window_high, high);
}

TEST(SceneCache, TransferFunctionIsUploadedOnlyWhenItsNameChanges) {
  iotest::TempDir tmp;
  SceneSettings s = dataset("sphere");
  SceneCache cache(SceneCache::series_of(s));
  Recorder r;
  cache.prepare(s, r);
  EXPECT_EQ(r.tf_uploads, 1);
  EXPECT_EQ(r.tf_name, "fire");  // auto: the dataset's own preset

  // Other settings change the scene only.
  s.camera.azimuth = 120.0;
  s.features.shading = false;
  s.background = 0x102030;
  cache.prepare(s, r);
  EXPECT_EQ(r.tf_uploads, 1);

  s.transfer_function = "bone";
  cache.prepare(s, r);
  cache.prepare(s, r);
  EXPECT_EQ(r.tf_uploads, 2);
  EXPECT_EQ(r.tf_name, "bone");

  // A file is read once per name (not again while the name stays).
  const std::string file = tmp.file("ramp.tf");
  iotest::write_text(file, "0 0 0 0 0\n1 1 1 1 1\n");
  s.transfer_function = file;
  cache.prepare(s, r);
  iotest::write_text(file, "not a transfer function\n");
  cache.prepare(s, r);
  EXPECT_EQ(r.tf_uploads, 3);
  EXPECT_EQ(r.tf_name, file);

  // "auto" follows the dataset, so another dataset is another transfer function.
  s.transfer_function = "auto";
  cache.prepare(s, r);
  EXPECT_EQ(r.tf_uploads, 4);
  s.dataset = "supernova";
  cache.prepare(s, r);
  EXPECT_EQ(r.tf_uploads, 5);
  EXPECT_EQ(r.tf_name, "supernova");
  EXPECT_EQ(r.volume_uploads, 1);  // the dataset is built once per stream
}

TEST(SceneCache, FailedTransferFunctionIsNotMarkedUploaded) {
  iotest::TempDir tmp;
  SceneSettings s = dataset("sphere");
  SceneCache cache(SceneCache::series_of(s));
  Recorder r;
  s.transfer_function = tmp.file("missing.tf");
  EXPECT_THROW(cache.prepare(s, r), TransferFunctionError);
  EXPECT_EQ(r.tf_uploads, 0);
  EXPECT_EQ(r.volume_uploads, 1);
  iotest::write_text(s.transfer_function, "0 0 0 0 0\n1 1 1 1 1\n");
  cache.prepare(s, r);
  EXPECT_EQ(r.tf_uploads, 1);
  EXPECT_EQ(r.volume_uploads, 1);
}

TEST(SceneCache, ResolvesPresetsFilesAndAuto) {
  SceneSettings s = dataset("marschner-lobb");
  EXPECT_EQ(balance::resolve_transfer_function(s).name, "iso");
  s.transfer_function = "";
  EXPECT_EQ(balance::resolve_transfer_function(s).name, "iso");
  s.transfer_function = "cool-warm";
  EXPECT_EQ(balance::resolve_transfer_function(s).name, "cool-warm");
  s.location = "volume.nrrd";  // a file: auto is the preset for files
  s.transfer_function = "auto";
  EXPECT_EQ(balance::auto_transfer_function(s), "ct-soft");
  s.transfer_function = "no-such-preset-or-file";
  EXPECT_THROW(balance::resolve_transfer_function(s), TransferFunctionError);
}

TEST(SceneCache, SceneCarriesTheRequestSettings) {
  SceneSettings s = dataset("sphere");
  s.camera.azimuth = 45.0;
  s.camera.elevation = -10.0;
  s.camera.distance = 3.0;
  s.camera.fov = 50.0;
  s.features.jitter = true;
  s.features.clip = true;
  s.clip_lo = glm::vec3(0.1f, 0.2f, 0.3f);
  s.clip_hi = glm::vec3(0.7f, 0.8f, 0.9f);
  s.step = 0.25;
  s.background = 0xff8000;
  SceneCache cache(SceneCache::series_of(s));
  Recorder r;
  const Scene scene = cache.prepare(s, r);
  EXPECT_EQ(scene.camera, s.camera);
  EXPECT_TRUE(scene.features == s.features);
  EXPECT_EQ(scene.clip_lo, s.clip_lo);
  EXPECT_EQ(scene.clip_hi, s.clip_hi);
  EXPECT_EQ(scene.step_voxels, 0.25);
  EXPECT_EQ(scene.background, glm::vec3(1.0f, 128 / 255.0f, 0.0f));
  EXPECT_EQ(r.volume_source, "dataset:sphere");
}
