// SPDX-License-Identifier: LGPL-2.1-or-later
// Robustness: deterministic random corruptions of valid NRRD, NIfTI and
// control-point files.  Each must either load consistently or throw the
// module's error type: never another exception, a crash or a huge allocation
// (run under ASan/UBSan to check memory safety as well).
#include <random>

#include "io_test_util.h"
#include "render/io/camera_path.h"
#include "render/io/transfer_function.h"
#include "render/io/volume.h"

using balance::Volume;
using balance::VolumeError;
using iotest::Bytes;

namespace {

// 300 rounds per format by default; BALANCE_CORRUPT_ROUNDS raises it for a
// longer local run under the sanitizers.
const int kRounds = [] {
  const char *env = std::getenv("BALANCE_CORRUPT_ROUNDS");
  return env && std::atoi(env) > 0 ? std::atoi(env) : 300;
}();

Bytes mutate(Bytes b, std::mt19937 &rng, size_t region) {
  if (b.empty()) return b;
  region = std::min(region, b.size());
  std::uniform_int_distribution<int> kind(0, 5), byte(0, 255);
  const int edits = 1 + int(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    const size_t at = rng() % region;
    switch (kind(rng)) {
      case 0:
        b[at] = uint8_t(byte(rng));
        break;  // random byte
      case 1:
        b[at] = uint8_t('0' + rng() % 10);
        break;  // digit
      case 2:
        b[at] ^= uint8_t(1u << (rng() % 8));
        break;  // bit flip
      case 3:
        b.erase(b.begin() + long(at));
        region = std::min(region, b.size());
        break;
      case 4:
        b.insert(b.begin() + long(at), uint8_t("9 -\n:#"[rng() % 6]));
        break;
      default:
        b.resize(at + 1);
        region = std::min(region, b.size());
        break;  // truncate
    }
    if (b.empty()) break;
  }
  return b;
}

void load_or_volume_error(const std::string &path) {
  try {
    const Volume v = balance::load_volume(path);
    ASSERT_EQ(v.data.size(), v.voxel_count());
    for (float x : v.data) ASSERT_TRUE(std::isfinite(x));
    ASSERT_LE(v.min_value, v.max_value);
    ASSERT_LT(v.window_low, v.window_high);
  } catch (const VolumeError &) {
  }
}

}  // namespace

TEST(CorruptInputs, NrrdHeadersAndData) {
  iotest::TempDir tmp;
  std::mt19937 rng(1234);
  const std::string header =
      "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\nspacings: 1 2 3\nendian: big\n"
      "encoding: raw\nbyte skip: 0\n\n";
  Bytes raw(header.begin(), header.end());
  const Bytes data = iotest::pack<int16_t>(std::vector<int16_t>(24, 7), true);
  const Bytes good = iotest::concat(raw, data);
  const std::string gzh = "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: gzip\n\n";
  const Bytes good_gz = iotest::concat(Bytes(gzh.begin(), gzh.end()),
                                       iotest::gzip_bytes(iotest::pack<float>(std::vector<float>(24, 0.5f))));
  for (int i = 0; i < kRounds; ++i) {
    const std::string p = tmp.file("m" + std::to_string(i % 8) + ".nrrd");
    iotest::write_file(p, mutate(i % 2 ? good : good_gz, rng, i % 3 ? header.size() : good.size()));
    load_or_volume_error(p);
    if (HasFatalFailure()) return;
  }
}

TEST(CorruptInputs, NiftiHeaders) {
  iotest::TempDir tmp;
  std::mt19937 rng(99);
  iotest::NiftiSpec s;
  s.dim[0] = 3;
  s.dim[1] = 4;
  s.dim[2] = 3;
  s.dim[3] = 2;
  s.datatype = 4;
  s.bitpix = 16;
  const Bytes good = iotest::concat(iotest::nifti_header(s), iotest::pack<int16_t>(std::vector<int16_t>(24, 3)));
  for (int i = 0; i < kRounds; ++i) {
    const bool gz = i % 3 == 0;
    const std::string p = tmp.file("m" + std::to_string(i % 8) + (gz ? ".nii.gz" : ".nii"));
    const Bytes m = mutate(good, rng, 352);
    iotest::write_file(p, gz ? iotest::gzip_bytes(m) : m);
    load_or_volume_error(p);
    if (HasFatalFailure()) return;
  }
}

TEST(CorruptInputs, TextFormats) {
  std::mt19937 rng(5);
  const std::string tf = "# tf\n0 0 0 0 0\n0.5 1 0.5 0 0.2\n1 1 1 1 0.8\n";
  const std::string cam = "0 0 10 2 30\n1.5 90 20 1.5\n4 200 -30 3 45\n";
  for (int i = 0; i < kRounds; ++i) {
    const Bytes a = mutate(Bytes(tf.begin(), tf.end()), rng, tf.size());
    try {
      balance::tf_parse(std::string(a.begin(), a.end()), "m.tf");
    } catch (const balance::TransferFunctionError &) {
    }
    const Bytes c = mutate(Bytes(cam.begin(), cam.end()), rng, cam.size());
    try {
      const balance::CameraPath p = balance::CameraPath::parse(std::string(c.begin(), c.end()), "m.cam");
      const double step = std::max(0.25, p.duration() / 64);
      for (double t = -1; t < p.duration() + 1; t += step) {
        const balance::CameraPose q = p.at(t);
        ASSERT_TRUE(q.distance > 0 && q.elevation >= -90 && q.elevation <= 90 && q.fov > 0 && q.fov < 180);
      }
    } catch (const balance::CameraPathError &) {
    }
  }
}
