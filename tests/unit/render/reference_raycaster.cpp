// SPDX-License-Identifier: LGPL-2.1-or-later
#include "reference_raycaster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace balance::testing {

namespace {

using dvec3 = glm::dvec3;

// Trilinear interpolation with clamp-to-edge, voxel centres at (i + 0.5) / n.
double sample(const Volume &v, dvec3 tex) {
  auto axis = [](double t, int n, int &i0, int &i1, double &w) {
    const double u = std::clamp(t * n - 0.5, 0.0, static_cast<double>(n - 1));
    i0 = static_cast<int>(std::floor(u));
    i1 = std::min(i0 + 1, n - 1);
    w = u - i0;
  };
  int x0, x1, y0, y1, z0, z1;
  double wx, wy, wz;
  axis(tex.x, v.nx, x0, x1, wx);
  axis(tex.y, v.ny, y0, y1, wy);
  axis(tex.z, v.nz, z0, z1, wz);
  auto lerp = [](double a, double b, double w) { return a + (b - a) * w; };
  const double c00 = lerp(v.at(x0, y0, z0), v.at(x1, y0, z0), wx);
  const double c10 = lerp(v.at(x0, y1, z0), v.at(x1, y1, z0), wx);
  const double c01 = lerp(v.at(x0, y0, z1), v.at(x1, y0, z1), wx);
  const double c11 = lerp(v.at(x0, y1, z1), v.at(x1, y1, z1), wx);
  return lerp(lerp(c00, c10, wy), lerp(c01, c11, wy), wz);
}

glm::dvec4 tf_lookup(const TransferFunction &tf, double u) {
  const double x = std::clamp(u, 0.0, 1.0) * 255.0;
  const int i = std::min(static_cast<int>(std::floor(x)), 254);
  const double w = x - i;
  return glm::dvec4(tf.table[i]) * (1.0 - w) + glm::dvec4(tf.table[i + 1]) * w;
}

}  // namespace

std::vector<glm::dvec4> reference_passes(const Volume &vol, const TransferFunction &tf, const Scene &scene, int width,
                                         int height) {
  const dvec3 dims(vol.nx, vol.ny, vol.nz);
  const dvec3 extent = dims * dvec3(vol.spacing);
  const double largest = std::max(extent.x, std::max(extent.y, extent.z));
  const dvec3 half = 0.5 * extent / largest;
  const dvec3 voxel = 2.0 * half / dims;
  const double voxel_len = std::min(voxel.x, std::min(voxel.y, voxel.z));
  const double h = scene.step_voxels * voxel_len;
  const double pass_voxels = 4.0 * h / voxel_len;
  const double span = scene.window_high - scene.window_low;
  const double inv_span = span > 0 ? 1.0 / span : 1e30;

  // Camera, as documented: eye on the orbit sphere about the focal point,
  // looking at it.
  const double az = glm::radians(scene.camera.azimuth);
  const double el = glm::radians(std::clamp(scene.camera.elevation, -89.5, 89.5));
  const dvec3 offset =
      scene.camera.distance * dvec3(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  const dvec3 eye = scene.camera.focal + offset;
  const dvec3 fwd = glm::normalize(-offset);
  const dvec3 right = glm::normalize(glm::cross(fwd, dvec3(0, 1, 0)));
  const dvec3 up = glm::cross(right, fwd);
  const double th = std::tan(glm::radians(scene.camera.fov) / 2.0);
  const double ta = th * width / height;

  dvec3 lo = -half, hi = half;
  if (scene.features.clip) {
    lo = -half + 2.0 * half * dvec3(scene.clip_lo);
    hi = -half + 2.0 * half * dvec3(scene.clip_hi);
  }

  std::vector<glm::dvec4> out(static_cast<size_t>(width) * height * 4, glm::dvec4(0.0));
  for (int py = 0; py < height; ++py)
    for (int px = 0; px < width; ++px) {
      const double nx = (2.0 * (px + 0.5) / width - 1.0) * ta;
      const double ny = (1.0 - 2.0 * (py + 0.5) / height) * th;
      const dvec3 dir = glm::normalize(nx * right + ny * up + fwd);
      double t0 = 0, t1 = std::numeric_limits<double>::max();
      for (int a = 0; a < 3; ++a) {
        const double ta0 = (lo[a] - eye[a]) / dir[a], ta1 = (hi[a] - eye[a]) / dir[a];
        t0 = std::max(t0, std::min(ta0, ta1));
        t1 = std::min(t1, std::max(ta0, ta1));
      }
      glm::dvec4 *passes = &out[(static_cast<size_t>(py) * width + px) * 4];
      if (t1 > t0) {
        double offset = 0.0;
        if (scene.features.jitter) {
          uint32_t hsh = static_cast<uint32_t>(px) * 1973u + static_cast<uint32_t>(py) * 9277u + 26699u;
          hsh = (hsh ^ (hsh >> 13u)) * 0x5bd1e995u;
          hsh ^= hsh >> 15u;
          offset = (hsh & 0xffffu) / 65536.0;
        }
        for (int pass = 0; pass < 4; ++pass) {
          glm::dvec4 acc(0.0);
          for (int m = 0;; ++m) {
            const double t = t0 + (offset + pass + 4.0 * m) * h;
            if (t >= t1) break;
            const dvec3 p = eye + t * dir;
            const dvec3 tex = p / (2.0 * half) + 0.5;
            const double v = sample(vol, tex);
            glm::dvec4 c = tf_lookup(tf, (v - scene.window_low) * inv_span);
            c.a = 1.0 - std::pow(std::clamp(1.0 - c.a, 0.0, 1.0), pass_voxels);
            if (c.a <= 0.0) continue;
            dvec3 rgb(c);
            if (scene.features.shading) {
              const dvec3 d = 1.0 / dims;
              dvec3 g(sample(vol, tex + dvec3(d.x, 0, 0)) - sample(vol, tex - dvec3(d.x, 0, 0)),
                      sample(vol, tex + dvec3(0, d.y, 0)) - sample(vol, tex - dvec3(0, d.y, 0)),
                      sample(vol, tex + dvec3(0, 0, d.z)) - sample(vol, tex - dvec3(0, 0, d.z)));
              g *= inv_span;
              const double len = glm::length(g);
              if (len >= 1e-4) {
                const dvec3 n = -g / len, l = -dir;
                const double diff = std::abs(glm::dot(n, l));
                const double spec = std::pow(std::abs(glm::dot(n, glm::normalize(l - dir))), 32.0);
                rgb = rgb * (0.3 + 0.7 * diff) + dvec3(0.25 * spec);
              }
            }
            acc += (1.0 - acc.a) * glm::dvec4(c.a * rgb, c.a);
            if (acc.a >= scene.termination) break;
          }
          passes[pass] = acc;
        }
      }
    }
  return out;
}

void composite_rgba8(const glm::dvec4 &c, const Scene &scene, uint8_t *o) {
  const dvec3 bg(scene.background);
  const dvec3 rgb = glm::clamp(dvec3(c) + (1.0 - std::clamp(c.a, 0.0, 1.0)) * bg, 0.0, 1.0);
  for (int k = 0; k < 3; ++k) o[k] = static_cast<uint8_t>(std::lround(rgb[k] * 255.0));
  o[3] = 255;
}

std::vector<uint8_t> reference_render_passes(const Volume &vol, const TransferFunction &tf, const Scene &scene,
                                             int width, int height, unsigned pass_mask) {
  const auto passes = reference_passes(vol, tf, scene, width, height);
  int count = 0;
  for (int p = 0; p < 4; ++p) count += (pass_mask >> p) & 1;
  std::vector<uint8_t> out(static_cast<size_t>(width) * height * 4);
  for (size_t i = 0; i < out.size() / 4; ++i) {
    glm::dvec4 mean(0.0);
    for (int p = 0; p < 4; ++p)
      if ((pass_mask >> p) & 1) mean += passes[i * 4 + p];
    composite_rgba8(count ? mean / static_cast<double>(count) : mean, scene, &out[i * 4]);
  }
  return out;
}

std::vector<uint8_t> reference_render(const Volume &vol, const TransferFunction &tf, const Scene &scene, int width,
                                      int height) {
  return reference_render_passes(vol, tf, scene, width, height, 0xf);
}

double psnr_rgb(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b) {
  double se = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = static_cast<double>(a[i]) - b[i];
    se += d * d;
    ++n;
  }
  if (se == 0.0 || n == 0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(255.0 * 255.0 / (se / n));
}

}  // namespace balance::testing
