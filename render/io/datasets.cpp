// SPDX-License-Identifier: LGPL-2.1-or-later
// Procedural volumes.  Coordinates: sample i of an axis with n samples sits at
// -1 + 2 i / (n - 1) (rayleigh-taylor's long z axis spans [-2, 2] with 2n
// samples, so voxels stay cubic).
//
// marschner-lobb (Marschner & Lobb, "An evaluation of reconstruction filters
//   for volume rendering", Visualization '94), f_M = 6, alpha = 0.25:
//     rho(x,y,z) = (1 - sin(pi z / 2) + alpha (1 + rho_r(sqrt(x^2 + y^2))))
//                  / (2 (1 + alpha)),   rho_r(r) = cos(2 pi f_M cos(pi r / 2)),
//   values in [0, 1].
// sphere: f = max(0, 1 - |p|^2), smooth inside the unit ball (gradient -2p),
//   0 outside; iso-surface f = c is the sphere of radius sqrt(1 - c).
// supernova: a turbulent shell: Gaussian radial profile around a radius that a
//   5-octave value-noise fBm displaces, modulated by a finer 3-octave fBm for
//   filaments, plus a small dense core.
// rayleigh-taylor: heavy fluid (1) above light fluid (0) with a diffuse
//   interface (tanh profile) displaced by fixed Fourier modes, mapped so that
//   light fluid rises in broad bubbles and heavy fluid falls in narrow spikes,
//   and roughened by fBm inside the mixing layer.
// Value noise: lattice values from an integer hash (fixed seeds), quintic
// interpolation; identical on every run and platform with IEEE floats.
#include "render/io/datasets.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace balance {
namespace {

constexpr double kPi = 3.14159265358979323846;

float axis_coord(int i, int n) { return n > 1 ? -1.0f + 2.0f * float(i) / float(n - 1) : 0.0f; }

// --- value noise -------------------------------------------------------------

uint32_t hash3(int32_t x, int32_t y, int32_t z, uint32_t seed) {
  uint32_t h = seed * 0x9E3779B9u;
  h ^= uint32_t(x) * 0x8DA6B343u;
  h ^= uint32_t(y) * 0xD8163841u;
  h ^= uint32_t(z) * 0xCB1AB31Fu;
  // murmur3 finaliser: full avalanche of the lattice coordinates.
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return h;
}

float lattice(int32_t x, int32_t y, int32_t z, uint32_t seed) {
  return float(hash3(x, y, z, seed) >> 8) * (2.0f / 16777215.0f) - 1.0f;  // [-1, 1]
}

float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }
float lerp(float a, float b, float t) { return a + (b - a) * t; }

float value_noise(float x, float y, float z, uint32_t seed) {
  const float fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const int32_t ix = int32_t(fx), iy = int32_t(fy), iz = int32_t(fz);
  const float tx = fade(x - fx), ty = fade(y - fy), tz = fade(z - fz);
  float c[2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      c[dz][dy] = lerp(lattice(ix, iy + dy, iz + dz, seed), lattice(ix + 1, iy + dy, iz + dz, seed), tx);
  return lerp(lerp(c[0][0], c[0][1], ty), lerp(c[1][0], c[1][1], ty), tz);
}

// Fractal sum normalised by the sum of amplitudes: result in [-1, 1].
float fbm(float x, float y, float z, int octaves, uint32_t seed) {
  float sum = 0.0f, amp = 1.0f, norm = 0.0f, f = 1.0f;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * value_noise(x * f, y * f, z * f, seed + uint32_t(o) * 1013u);
    norm += amp;
    amp *= 0.5f;
    f *= 2.0f;
  }
  return sum / norm;
}

// --- datasets ------------------------------------------------------------------

Volume blank(const std::string &name, int nx, int ny, int nz) {
  Volume v;
  v.nx = nx;
  v.ny = ny;
  v.nz = nz;
  v.source = "dataset:" + name;
  v.data.resize(size_t(nx) * size_t(ny) * size_t(nz));
  return v;
}

Volume marschner_lobb(int n) {
  constexpr double fM = 6.0, alpha = 0.25;
  Volume v = blank("marschner-lobb", n, n, n);
  // rho_r depends on (x, y) only and the z term on z only: tabulate both.
  std::vector<float> radial(size_t(n) * size_t(n));
  std::vector<float> axial(static_cast<size_t>(n));
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const double px = axis_coord(x, n), py = axis_coord(y, n);
      const double r = std::sqrt(px * px + py * py);
      radial[size_t(y) * n + x] = float(alpha * (1.0 + std::cos(2.0 * kPi * fM * std::cos(kPi * r / 2.0))));
    }
  for (int z = 0; z < n; ++z) axial[z] = float(1.0 - std::sin(kPi * axis_coord(z, n) / 2.0));
  const float scale = float(1.0 / (2.0 * (1.0 + alpha)));
  size_t i = 0;
  for (int z = 0; z < n; ++z)
    for (size_t xy = 0; xy < radial.size(); ++xy) v.data[i++] = (axial[z] + radial[xy]) * scale;
  return v;
}

Volume sphere(int n) {
  Volume v = blank("sphere", n, n, n);
  size_t i = 0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const float px = axis_coord(x, n), py = axis_coord(y, n), pz = axis_coord(z, n);
        v.data[i++] = std::max(0.0f, 1.0f - (px * px + py * py + pz * pz));
      }
  return v;
}

Volume supernova(int n) {
  constexpr float kRadius = 0.6f, kDisplace = 0.18f, kWidth = 0.07f, kCore = 0.12f;
  Volume v = blank("supernova", n, n, n);
  size_t i = 0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x, ++i) {
        const float px = axis_coord(x, n), py = axis_coord(y, n), pz = axis_coord(z, n);
        const float r = std::sqrt(px * px + py * py + pz * pz);
        float d = 0.7f * std::exp(-(r / kCore) * (r / kCore));
        // Beyond 4 widths of the farthest displaced shell the profile is < 1e-7.
        if (std::fabs(r - kRadius) < kDisplace + 4.0f * kWidth) {
          const float n1 = fbm(2.5f * px + 11.3f, 2.5f * py + 7.1f, 2.5f * pz + 3.7f, 5, 1u);
          const float t = (r - (kRadius + kDisplace * n1)) / kWidth;
          const float shell = std::exp(-t * t);
          if (shell > 1e-4f) {
            const float n2 = fbm(6.0f * px, 6.0f * py, 6.0f * pz, 3, 2u);
            d += shell * std::min(1.0f, std::max(0.0f, 0.6f + 0.8f * n2));
          }
        }
        v.data[i] = std::min(1.0f, d);
      }
  return v;
}

Volume rayleigh_taylor(int n) {
  const int nz = 2 * n;
  Volume v = blank("rayleigh-taylor", n, n, nz);
  struct Mode {
    float kx, ky, phx, phy, amp;
  };
  static const Mode modes[] = {
      {1, 1, 0.0f, 0.3f, 1.0f}, {2, 1, 1.1f, 0.2f, 0.6f},  {1, 3, 2.3f, 1.7f, 0.5f}, {3, 2, 0.7f, 2.9f, 0.45f},
      {4, 4, 1.9f, 0.4f, 0.3f}, {5, 3, 2.6f, 1.2f, 0.25f}, {6, 7, 0.3f, 2.2f, 0.2f}, {8, 5, 1.4f, 0.9f, 0.15f},
  };
  auto modes_at = [&](float px, float py) {
    float s = 0.0f;
    for (const Mode &m : modes)
      s += m.amp * std::cos(float(kPi) * m.kx * px + m.phx) * std::cos(float(kPi) * m.ky * py + m.phy);
    return s;
  };
  // Normalise the mode sum to [-1, 1] by its peak on a fixed 128^2 grid (the
  // same for every size, so the shape does not change with resolution).
  float peak = 0.0f;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) peak = std::max(peak, std::fabs(modes_at(axis_coord(x, 128), axis_coord(y, 128))));
  constexpr float kHeight = 1.2f, kDelta = 0.04f, kRough = 0.12f;
  // Interface height per column: s in [-1, 1], g(s) = 1 - 2((1 - s)/2)^3 keeps
  // most of the plane high (broad bubbles of light fluid) and dips deep only
  // near s = -1 (narrow spikes of heavy fluid).
  std::vector<float> height(size_t(n) * size_t(n));
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float s = std::min(1.0f, std::max(-1.0f, modes_at(axis_coord(x, n), axis_coord(y, n)) / peak));
      const float u = 0.5f * (1.0f - s);
      height[size_t(y) * n + x] = kHeight * (1.0f - 2.0f * u * u * u);
    }
  size_t i = 0;
  for (int z = 0; z < nz; ++z) {
    const float pz = 2.0f * axis_coord(z, nz);  // [-2, 2]
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x, ++i) {
        float d = pz - height[size_t(y) * n + x];
        // tanh saturates in float beyond |d| ~ 9 kDelta: no noise needed there.
        if (std::fabs(d) < kRough + 10.0f * kDelta) {
          const float px = axis_coord(x, n), py = axis_coord(y, n);
          d -= kRough * fbm(3.0f * px, 3.0f * py, 3.0f * pz, 4, 3u);
          v.data[i] = 0.5f * (1.0f + std::tanh(d / kDelta));
        } else {
          v.data[i] = d > 0 ? 1.0f : 0.0f;
        }
      }
  }
  return v;
}

struct Entry {
  const char *name;
  Volume (*make)(int);
};
const Entry kDatasets[] = {
    {"marschner-lobb", marschner_lobb},
    {"supernova", supernova},
    {"rayleigh-taylor", rayleigh_taylor},
    {"sphere", sphere},
};

}  // namespace

std::vector<std::string> dataset_names() {
  std::vector<std::string> names;
  for (const Entry &e : kDatasets) names.push_back(e.name);
  return names;
}

Volume make_dataset(const std::string &name, int size) {
  for (const Entry &e : kDatasets) {
    if (name != e.name) continue;
    if (size < kMinDatasetSize || size > kMaxDatasetSize)
      throw VolumeError("dataset '" + name + "': size " + std::to_string(size) + " is outside " +
                        std::to_string(kMinDatasetSize) + ".." + std::to_string(kMaxDatasetSize));
    Volume v = e.make(size);
    finalize_volume(v);
    // The natural range of an analytic field is the useful window.
    v.window_low = v.min_value;
    v.window_high = v.max_value > v.min_value ? v.max_value : v.min_value + 1.0f;
    return v;
  }
  std::string list;
  for (const Entry &e : kDatasets) list += std::string(list.empty() ? "" : ", ") + e.name;
  throw VolumeError("unknown dataset '" + name + "'; expected one of " + list);
}

std::string dataset_default_tf(const std::string &name) {
  if (name == "supernova") return "supernova";
  if (name == "rayleigh-taylor") return "interface";
  if (name == "marschner-lobb") return "iso";
  if (name == "sphere") return "fire";
  return "ct-soft";
}

}  // namespace balance
