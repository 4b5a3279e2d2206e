// SPDX-License-Identifier: LGPL-2.1-or-later
// VolumeCache (render/volume_cache.h): one copy per key while someone holds
// it, freed with the last holder, one load for concurrent askers, a failed
// load cached as nothing; SceneCache instances showing the same file share it.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "render/scene_cache.h"
#include "render/volume_cache.h"

using balance::Volume;
using balance::VolumeCache;

namespace {

Volume small(float v) {
  Volume vol;
  vol.nx = vol.ny = vol.nz = 2;
  vol.data.assign(8, v);
  return vol;
}

}  // namespace

TEST(VolumeCache, SharedWhileHeldFreedAfter) {
  int loads = 0;
  auto load = [&] {
    ++loads;
    return small(1.0f);
  };
  auto a = VolumeCache::get("test:shared", load);
  auto b = VolumeCache::get("test:shared", load);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(loads, 1);
  std::weak_ptr<const Volume> w = a;
  a.reset();
  b.reset();
  EXPECT_TRUE(w.expired());
  auto c = VolumeCache::get("test:shared", load);
  EXPECT_EQ(loads, 2);
  EXPECT_NE(VolumeCache::get("test:other", load).get(), c.get());
}

TEST(VolumeCache, ConcurrentAskersWaitForOneLoad) {
  std::atomic<int> loads{0};
  auto load = [&] {
    ++loads;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return small(2.0f);
  };
  std::vector<std::shared_ptr<const Volume>> got(6);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < got.size(); ++i)
    threads.emplace_back([&, i] { got[i] = VolumeCache::get("test:concurrent", load); });
  for (auto &t : threads) t.join();
  EXPECT_EQ(loads.load(), 1);
  for (auto &g : got) EXPECT_EQ(g.get(), got[0].get());
}

TEST(VolumeCache, FailedLoadIsNotCached) {
  int calls = 0;
  EXPECT_THROW(VolumeCache::get("test:fail",
                                [&]() -> Volume {
                                  ++calls;
                                  throw balance::VolumeError("no such volume");
                                }),
               balance::VolumeError);
  auto v = VolumeCache::get("test:fail", [&] {
    ++calls;
    return small(3.0f);
  });
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(v->data[0], 3.0f);
}

TEST(VolumeCache, KeysTellRawParametersApart) {
  balance::RawParams a, b;
  a.nx = a.ny = a.nz = 4;
  b = a;
  b.header_skip = 8;
  EXPECT_NE(VolumeCache::file_key("x.raw", a), VolumeCache::file_key("x.raw", b));
  EXPECT_EQ(VolumeCache::file_key("x.raw", a), VolumeCache::file_key("x.raw", a));
  EXPECT_NE(VolumeCache::dataset_key("sphere", 16), VolumeCache::dataset_key("sphere", 32));
}

TEST(VolumeCache, SceneCachesShareTheDataset) {
  balance::SceneSettings s;
  s.dataset = "sphere";
  s.dataset_size = 8;
  balance::SceneCache one(balance::SceneCache::series_of(s)), two(balance::SceneCache::series_of(s));
  int t = 0;
  const Volume *a = &one.volume(s, t);
  const Volume *b = &two.volume(s, t);
  EXPECT_EQ(a, b);
  const auto st = VolumeCache::stats();
  EXPECT_GE(st.live, 1u);
  EXPECT_GE(st.hits, 1u);
}
