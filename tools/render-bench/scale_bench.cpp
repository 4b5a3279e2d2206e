// SPDX-License-Identifier: LGPL-2.1-or-later
// render-bench scale: the renderer's costs as the volume grows.
//
// For synthetic volumes of edge^3 voxels (a head-like field: air, a skin
// shell, a skull shell, a brain of smooth folds; written as .nhdr + raw of
// the chosen sample type, so that the real loader is timed) and for the given
// real volumes it measures, each phase on its own:
//   - load: load_volume (read, convert to float, window and NaN scan);
//   - upload: the volume texture (R32F, or its bricks: render/bricks.h), the
//     raycaster's set_volume on top of it (min/max grid, skip texture, the
//     half-float scan), the gradient volume (RGBA16F, where it fits the
//     256 MiB budget; render/gradient_volume.h) and the first skip map of the
//     transfer function (occupancy and distance map);
//   - memory: the bytes of each texture the raycaster holds;
//   - render: the full frame-time=0 render (begin_frame, refine_within(0),
//     resolve; as `render-bench peer` times it), per frame and per sample
//     taken, at each frame size; shading on, step 0.5 voxel, the sparse
//     transfer function of `render-bench peer` over the volume's window, the
//     default orbit pose.  Median of --repeat renders after one warm-up;
//     volumes with an edge >= --big-edge are rendered once after the warm-up.
// First it probes what one 3D texture may hold on this GL: its
// GL_MAX_3D_TEXTURE_SIZE and whether an R32F and an RGBA16F texture of each
// edge can be allocated (storage only, no upload).  Markdown on stdout.
#include "tools/render-bench/scale_bench.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "render/bricks.h"
#include "render/egl_context.h"
#include "render/gradient_volume.h"
#include "render/io/transfer_function.h"
#include "render/io/volume.h"
#include "render/renderer.h"
#include "render/skip_map.h"
#include "render/volume_texture_cache.h"
#include "tools/common/cli.h"
#include "tools/render-bench/bench_stats.h"

namespace fs = std::filesystem;

namespace balance {

namespace {

using clock_type = std::chrono::steady_clock;

double since(clock_type::time_point t0) { return std::chrono::duration<double>(clock_type::now() - t0).count(); }

double mib(double bytes) { return bytes / (1024.0 * 1024.0); }

// Resident memory of this process now (MiB), from /proc/self/statm.
double resident_mib() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return mib(double(resident) * 4096.0);
}

// The head-like field at voxel (x, y, z) of an n^3 grid, in 0..1: air 0
// outside radius 0.9, skin 0.35 to 0.85, skull 0.85 to 0.75, a brain of
// smooth folds (0.35..0.6) inside; each boundary smoothed over 2 % of the
// radius so that the field has gradients everywhere (no staircase).
float head_field(float r, float folds) {
  auto step = [](float edge, float r) {
    const float u = std::clamp((edge - r) / 0.02f + 0.5f, 0.0f, 1.0f);
    return u * u * (3.0f - 2.0f * u);
  };
  const float skin = step(0.9f, r), skull = step(0.85f, r) - step(0.75f, r), brain = step(0.72f, r);
  return 0.35f * (skin - skull - brain) * skin + 0.85f * skull + brain * (0.475f + 0.125f * folds);
}

enum class SampleType { u8, u16, f32 };

const char *type_name(SampleType t) {
  return t == SampleType::u8 ? "uint8" : t == SampleType::u16 ? "uint16" : "float";
}
size_t type_bytes(SampleType t) { return t == SampleType::u8 ? 1 : t == SampleType::u16 ? 2 : 4; }

// Writes dir/head<n>_<type>.nhdr and its raw data slice by slice; returns the
// header's path.
std::string write_synthetic(const fs::path &dir, int n, SampleType type) {
  const std::string stem = "head" + std::to_string(n) + "_" + type_name(type);
  const fs::path raw = dir / (stem + ".raw"), hdr = dir / (stem + ".nhdr");
  {
    std::ofstream h(hdr);
    h << "NRRD0004\ntype: "
      << (type == SampleType::u8    ? "uchar"
          : type == SampleType::u16 ? "ushort"
                                    : "float")
      << "\ndimension: 3\nsizes: " << n << " " << n << " " << n
      << "\nspacings: 1 1 1\nencoding: raw\nendian: little\ndata file: " << raw.filename().string() << "\n";
  }
  std::vector<float> wave(n);
  for (int i = 0; i < n; ++i) wave[i] = std::sin(12.0f * 3.14159265f * (i + 0.5f) / n);
  std::vector<char> slice(size_t(n) * n * type_bytes(type));
  std::ofstream out(raw, std::ios::binary);
  for (int z = 0; z < n; ++z) {
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const float fx = 2.0f * (x + 0.5f) / n - 1.0f, fy = 2.0f * (y + 0.5f) / n - 1.0f,
                    fz = 2.0f * (z + 0.5f) / n - 1.0f;
        const float r = std::sqrt(fx * fx + 1.2f * fy * fy + fz * fz);
        const float v = head_field(r, wave[x] * wave[y] * wave[z]);
        const size_t i = size_t(y) * n + x;
        if (type == SampleType::u8) {
          slice[i] = static_cast<char>(static_cast<uint8_t>(std::lround(v * 255.0f)));
        } else if (type == SampleType::u16) {
          const uint16_t s = static_cast<uint16_t>(std::lround(v * 4095.0f));
          std::memcpy(&slice[2 * i], &s, 2);
        } else {
          const float s = v * 1000.0f - 200.0f;
          std::memcpy(&slice[4 * i], &s, 4);
        }
      }
    out.write(slice.data(), static_cast<std::streamsize>(slice.size()));
  }
  if (!out) throw std::runtime_error("writing " + raw.string() + " failed (disk full?)");
  return hdr.string();
}

// `render-bench peer`'s sparse transfer function: transparent up to a quarter
// of the window, then a ramp to 0.6.
TransferFunction sparse_tf() {
  return tf_from_points({{0.0f, {0.0f, 0.0f, 0.0f, 0.0f}},
                         {0.25f, {0.55f, 0.25f, 0.15f, 0.0f}},
                         {0.6f, {0.9f, 0.7f, 0.55f, 0.36f}},
                         {1.0f, {1.0f, 1.0f, 0.95f, 0.6f}}},
                        "sparse");
}

// Whether one texture of `edge`^3 texels in `format` can be allocated here.
bool can_allocate(int edge, GLenum format) {
  while (glGetError() != GL_NO_ERROR) {
  }
  GlTexture t = make_texture(GL_TEXTURE_3D);
  glTextureStorage3D(t.get(), 1, format, edge, edge, edge);
  glFinish();
  return glGetError() == GL_NO_ERROR;
}

struct Options {
  std::vector<int> edges{64, 128, 256, 512, 1024};
  std::vector<int> probe_edges{512, 600, 644, 800, 812, 1024, 2048};
  std::vector<SampleType> types{SampleType::u8, SampleType::u16, SampleType::f32};
  int wide_max_edge = 512;  // 16-bit and float volumes up to this edge
  std::vector<std::string> volumes;
  std::vector<std::pair<int, int>> sizes{{256, 150}, {1024, 600}};
  int repeat = 3, big_edge = 512;
  fs::path dir = "/tmp/render-bench-scale";
  bool keep = false;
  bool compare = false;  // also bricked under a quarter of its bytes, interleaved with one texture
};

const char *kUsage =
    "usage: render-bench scale [--edges 64,128,256,512,1024] [--types u8,u16,f32] [--wide-max-edge 512]\n"
    "         [--volumes a.nhdr,b.nii.gz] [--sizes 256x150,1024x600] [--repeat 3] [--big-edge 512]\n"
    "         [--dir /tmp/render-bench-scale] [--keep] [--probe-edges 512,600,644,800,812,1024,2048 | none]\n"
    "         [--compare-bricks]\n"
    "  synthetic edge^3 volumes of each type (16-bit and float only up to --wide-max-edge), then\n"
    "  --volumes; volumes with an edge >= --big-edge are rendered once.  --edges none: no synthetic.\n"
    "  --compare-bricks: each one-texture volume also bricked under a quarter of its bytes per texture, the two\n"
    "  renders interleaved: the time ratio and how many image bytes differ.\n";

bool parse(int argc, char **argv, Options &o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--edges") {
      o.edges.clear();
      const std::string v = next();
      if (v != "none")
        for (const std::string &e : split_list(v, ',')) o.edges.push_back(std::stoi(e));
    } else if (a == "--probe-edges") {
      o.probe_edges.clear();
      const std::string v = next();
      if (v != "none")
        for (const std::string &e : split_list(v, ',')) o.probe_edges.push_back(std::stoi(e));
    } else if (a == "--types") {
      o.types.clear();
      for (const std::string &t : split_list(next(), ','))
        o.types.push_back(t == "u8" ? SampleType::u8 : t == "u16" ? SampleType::u16 : SampleType::f32);
    } else if (a == "--wide-max-edge") {
      o.wide_max_edge = std::stoi(next());
    } else if (a == "--volumes") {
      o.volumes = split_list(next(), ',');
    } else if (a == "--sizes") {
      o.sizes.clear();
      for (const std::string &s : split_list(next(), ',')) {
        const auto wh = split_list(s, 'x');
        if (wh.size() != 2) throw std::invalid_argument("bad size " + s);
        o.sizes.emplace_back(std::stoi(wh[0]), std::stoi(wh[1]));
      }
    } else if (a == "--repeat") {
      o.repeat = std::max(1, std::stoi(next()));
    } else if (a == "--big-edge") {
      o.big_edge = std::stoi(next());
    } else if (a == "--dir") {
      o.dir = next();
    } else if (a == "--compare-bricks") {
      o.compare = true;
    } else if (a == "--keep") {
      o.keep = true;
    } else if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return false;
    } else {
      throw std::invalid_argument("unknown option " + a);
    }
  }
  return true;
}

// The one-texture renderer `one` against the same volume bricked under
// a quarter of its bytes per texture (2x2x2 bricks), frame after frame in turn: medians, their ratio and the
// images' difference.
void compare_bricked(ProgressiveRenderer &one, const std::shared_ptr<const Volume> &vol, const Scene &scene,
                     const TransferFunction &tf, const Options &o, int repeat) {
  ProgressiveRenderer b;
  const size_t cap = vol->voxel_count() * sizeof(float) / 4;
  b.raycaster().set_brick_limits(0, cap);
  b.set_volume(vol);
  b.set_transfer_function(tf);
  std::printf(
      "Bricked under %.1f MiB per texture: %s\n\n| frame | one texture ms | bricked ms | ratio |"
      " image bytes differing (max) |\n|---|---|---|---|---|\n",
      mib(double(cap)), b.raycaster().brick_layout_for(glm::ivec3(vol->nx, vol->ny, vol->nz)).describe().c_str());
  for (const auto &[w, h] : o.sizes) {
    std::vector<std::vector<uint8_t>> img(2, std::vector<uint8_t>(size_t(w) * h * 4));
    std::vector<double> t[2];
    ProgressiveRenderer *rs[2] = {&one, &b};
    for (int k = 0; k <= repeat; ++k)
      for (int i = 0; i < 2; ++i) {
        rs[i]->resize(w, h);
        const auto t0 = clock_type::now();
        rs[i]->begin_frame(scene);
        rs[i]->refine_within(0.0);
        rs[i]->resolve(img[i].data());
        if (k > 0) t[i].push_back(since(t0));  // k = 0: warm-up
      }
    size_t differ = 0;
    int max = 0;
    for (size_t i = 0; i < img[0].size(); ++i) {
      const int d = std::abs(int(img[0][i]) - int(img[1][i]));
      differ += d != 0;
      max = std::max(max, d);
    }
    const double a = bench_median(t[0]), c = bench_median(t[1]);
    std::printf("| %dx%d | %.1f | %.1f | %.2f | %zu of %zu (%d) |\n", w, h, 1e3 * a, 1e3 * c, c / a, differ,
                img[0].size(), max);
  }
  std::printf("\n");
}

std::string fmt_s(double s, const char *format = "%.3f") {
  char b[32];
  if (std::isnan(s))
    std::snprintf(b, sizeof b, "-");
  else
    std::snprintf(b, sizeof b, format, s);
  return std::string(b);
}

// One volume through every phase; prints its tables and returns its row of
// the summary (volume, bricks, load, upload, memory, each frame size).
std::string measure(const std::string &label, const std::string &path, const Options &o) {
  std::printf("### %s\n\n", label.c_str());
  std::fflush(stdout);
  auto t0 = clock_type::now();
  std::shared_ptr<const Volume> vol;
  try {
    vol = std::make_shared<const Volume>(load_volume(path));
  } catch (const std::exception &e) {
    std::printf("load failed: %s\n\n", e.what());
    return "| " + label + " | load failed: " + e.what() + " |";
  }
  const double load_s = since(t0);
  const glm::ivec3 dims(vol->nx, vol->ny, vol->nz);
  const size_t voxels = vol->voxel_count();
  std::printf("%dx%dx%d voxels (%.1f M), load %.2f s, resident %.0f MiB\n\n", dims.x, dims.y, dims.z, voxels * 1e-6,
              load_s, resident_mib());

  ProgressiveRenderer r;
  Raycaster &rc = r.raycaster();
  const BrickLayout layout = rc.brick_layout_for(dims);
  double tex_s = NAN;
  std::shared_ptr<const VolumeTexture> tex;
  if (layout.count() == 1) {
    t0 = clock_type::now();
    try {
      tex = VolumeTextureCache::get(vol);
    } catch (const std::exception &e) {
      std::printf("upload failed (one texture): %s\n\n", e.what());
      return "| " + label + " | upload failed: " + e.what() + " |";
    }
    tex_s = since(t0);
  }
  t0 = clock_type::now();
  try {
    r.set_volume(vol);  // with `tex` alive: the cached texture, the raycaster's own derived data on top
  } catch (const std::exception &e) {
    std::printf("upload failed: %s\n\n", e.what());
    return "| " + label + " | upload failed: " + e.what() + " |";
  }
  const double set_s = since(t0);
  if (layout.count() > 1) tex_s = set_s;

  Scene scene;
  scene.window_low = vol->window_low;
  scene.window_high = vol->window_high;
  scene.features.shading = true;
  const TransferFunction tf = sparse_tf();
  r.set_transfer_function(tf);

  // The gradient volume and the first skip map, each timed on its own
  // (the raycaster makes its own at its first cast).
  double grad_s = NAN, skip_s = NAN;
  if (tex && gradient_volume_fits(dims, rc.gradient_budget())) {
    GradientVolume g;
    g.compute(tex->name(), dims);  // compiles its program: a first, untimed run
    g.reset();
    t0 = clock_type::now();
    g.compute(tex->name(), dims);
    glFinish();
    grad_s = since(t0);
  }
  {
    SkipMap s;
    s.set_volume(*vol, skip_cell_voxels_for(dims));
    s.set_transfer_function(tf);
    t0 = clock_type::now();
    s.update(scene.window_low, scene.window_high);
    glFinish();
    skip_s = since(t0);
  }

  const bool big = std::max(dims.x, std::max(dims.y, dims.z)) >= o.big_edge;
  const int repeat = big ? 1 : o.repeat;
  struct Row {
    int w, h;
    double seconds;
    uint64_t samples;
  };
  std::vector<Row> rows;
  std::string failures;
  for (const auto &[w, h] : o.sizes) {
    r.resize(w, h);
    std::vector<uint8_t> image(size_t(w) * h * 4);
    auto frame = [&] {
      const auto t = clock_type::now();
      r.begin_frame(scene);
      r.refine_within(0.0);
      r.resolve(image.data());
      return since(t);
    };
    try {
      frame();  // compiles the variant, makes the gradient volume
      std::vector<double> times;
      for (int k = 0; k < repeat; ++k) times.push_back(frame());
      rows.push_back({w, h, bench_median(times), r.frame_totals().samples});
    } catch (const std::exception &e) {
      std::printf("render %dx%d failed: %s\n\n", w, h, e.what());
      failures += " render " + std::to_string(w) + "x" + std::to_string(h) + " failed: " + e.what();
    }
  }
  if (o.compare && layout.count() == 1) compare_bricked(r, vol, scene, tf, o, repeat);
  const RaycasterMemory mem = rc.memory();
  std::printf(
      "| volume | bricks | load s | volume texture s | set_volume s | gradient volume s | skip map s |"
      " volume MiB | gradient MiB | skip MiB |\n|---|---|---|---|---|---|---|---|---|---|\n");
  std::printf("| %s | %s | %.3f | %s | %s | %s | %s | %.1f | %s | %.2f |\n", label.c_str(), layout.describe().c_str(),
              load_s, fmt_s(tex_s).c_str(), fmt_s(layout.count() > 1 ? NAN : set_s).c_str(),
              grad_s == grad_s       ? fmt_s(grad_s).c_str()
              : mem.gradient_bytes   ? "per brick"
              : rc.gradient_budget() ? "over budget"
                                     : "off",
              fmt_s(skip_s).c_str(), mib(double(mem.volume_bytes)),
              mem.gradient_bytes ? fmt_s(mib(double(mem.gradient_bytes))).c_str() : "-", mib(double(mem.skip_bytes)));
  std::printf("\n| frame | renders | ms per frame | M samples | ns per sample |\n|---|---|---|---|---|\n");
  for (const Row &row : rows)
    std::printf("| %dx%d | %d | %.1f | %.2f | %.1f |\n", row.w, row.h, repeat, 1e3 * row.seconds, row.samples * 1e-6,
                row.samples ? 1e9 * row.seconds / double(row.samples) : NAN);
  std::printf("\nresident after rendering: %.0f MiB\n\n", resident_mib());
  std::fflush(stdout);
  char buf[512];
  // Bricks upload inside set_volume: one figure for both.
  const std::string upload = layout.count() > 1 ? fmt_s(set_s, "%.2f") + " (bricks, set_volume included)"
                                                : fmt_s(tex_s, "%.2f") + " + " + fmt_s(set_s, "%.2f");
  std::snprintf(buf, sizeof buf, "| %s | %dx%dx%d | %s | %.2f | %s | %s | %s | %.0f / %s / %.1f |", label.c_str(),
                dims.x, dims.y, dims.z, layout.describe().c_str(), load_s, upload.c_str(),
                grad_s == grad_s     ? fmt_s(grad_s, "%.2f").c_str()
                : mem.gradient_bytes ? "per brick, not timed"
                                     : "on the fly",
                fmt_s(skip_s, "%.3f").c_str(), mib(double(mem.volume_bytes)),
                mem.gradient_bytes ? fmt_s(mib(double(mem.gradient_bytes)), "%.0f").c_str() : "-",
                mib(double(mem.skip_bytes)));
  std::string row = buf;
  for (const Row &r : rows) {
    std::snprintf(buf, sizeof buf, " %.0f (%.0f) |", 1e3 * r.seconds,
                  r.samples ? 1e9 * r.seconds / double(r.samples) : NAN);
    row += buf;
  }
  return row + failures;
}

}  // namespace

int run_scale_bench(int argc, char **argv) {
  Options o;
  try {
    if (!parse(argc, argv, o)) return 0;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "render-bench scale: %s\n%s", e.what(), kUsage);
    return 2;
  }
  try {
    EglContext egl(-1);
    EglContext::ScopedCurrent current(egl);
    GLint max3d = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
    std::printf("# render-bench scale\n\nDevice: %s.  GL_MAX_3D_TEXTURE_SIZE %d; brick byte cap %.0f MiB.\n\n",
                egl.description().c_str(), max3d, mib(double(brick_byte_cap())));
    std::printf("One texture of edge^3 texels (storage only):\n\n| edge | R32F | RGBA16F |\n|---|---|---|\n");
    for (int e : o.probe_edges) {
      const bool r = e <= max3d && can_allocate(e, GL_R32F), g = e <= max3d && can_allocate(e, GL_RGBA16F);
      std::printf("| %d | %s (%.0f MiB) | %s (%.0f MiB) |\n", e, r ? "yes" : "no", mib(4.0 * e * e * e),
                  g ? "yes" : "no", mib(8.0 * e * e * e));
    }
    std::printf("\n");
    fs::create_directories(o.dir);
    std::vector<std::string> summary;
    for (int e : o.edges)
      for (SampleType t : o.types) {
        if (t != SampleType::u8 && e > o.wide_max_edge) continue;
        const auto t0 = clock_type::now();
        const std::string path = write_synthetic(o.dir, e, t);
        std::fprintf(stderr, "render-bench scale: wrote %s in %.1f s\n", path.c_str(), since(t0));
        summary.push_back(measure("head " + std::to_string(e) + "^3 " + type_name(t), path, o));
        if (!o.keep) {
          fs::remove(fs::path(path).replace_extension(".raw"));
          fs::remove(path);
        }
      }
    for (const std::string &v : o.volumes) summary.push_back(measure(fs::path(v).filename().string(), v, o));
    std::printf(
        "## Summary\n\n| volume | voxels | bricks | load s | upload s (texture + set_volume) | gradient volume s |"
        " skip map s | texture MiB (volume / gradient / skip) |");
    for (const auto &[w, h] : o.sizes) std::printf(" %dx%d ms (ns/sample) |", w, h);
    std::printf("\n|---|---|---|---|---|---|---|---|");
    for (size_t i = 0; i < o.sizes.size(); ++i) std::printf("---|");
    std::printf("\n");
    for (const std::string &row : summary) std::printf("%s\n", row.c_str());
  } catch (const std::exception &e) {
    std::fprintf(stderr, "render-bench scale: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace balance
