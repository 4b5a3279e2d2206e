// SPDX-License-Identifier: LGPL-2.1-or-later
// render-sample-cost: what one sample costs, and what empty-space skipping and
// the gradient volume save, on real volumes at a real frame size.
//
// For each volume file and transfer function (sparse: opacity 0 up to a
// quarter of the window, then a ramp to 0.6; dense: opacity from the bottom
// of the window) it renders the direct level-7 image at the orbit camera's
// default pose with shading on, in these variants, round-robin, --repeat
// times each:
//   baseline      the plain raycaster: every sample taken, gradients differenced
//                 on the fly (six reads), pow for the opacity correction and the
//                 specular term
//   all samples   the same with the cheaper opacity correction and specular term
//   skip          empty-space skipping
//   gradient      the precomputed gradient volume (one read)
//   skip+gradient both (the default)
//   unshaded      shading off, without and with skipping
//   cells of 8    skipping over cells of 8 voxels (the default for these sizes: 4)
//   termination   early ray termination at 0.95 and 0.999 instead of 0.99
// (with --experiments also edits of the shader: no sample counter,
// trilinear interpolation by hand over texelFetch and over a storage buffer,
// 8- and 16-bit unorm volume textures; cells of 16 voxels, an RGBA32F
// gradient volume, an R16F volume texture, workgroups of 32, 128 and 256;
// --tf none, no opacity anywhere, gives the cost of the rays alone)
// and prints per variant the median render time, the ratio to the baseline,
// the process's CPU time (llvmpipe's threads included; other load moves it
// less than wall time) and its ratio, the samples taken, the CPU time per
// sample and the PSNR against the baseline's image.  Markdown on stdout.
//
//   render-sample-cost --volumes a.nhdr,b.nii.gz [--size 1024x600] [--repeat 5] [--tf sparse,dense]
//                      [--experiments] [--save DIR]
// --save writes the baseline's and the default's images as PPM into DIR.
#include <algorithm>
#include <fstream>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/egl_context.h"
#include "render/io/transfer_function.h"
#include "render/io/volume.h"
#include "render/renderer.h"
#include "tools/common/cli.h"
#include "tools/render-bench/bench_stats.h"

using namespace balance;

namespace {

double median(std::vector<double> v) { return bench_median(std::move(v)); }

double psnr(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b) { return rgba_psnr(a, b); }

// CPU time of the process, llvmpipe's threads included: moves less with other
// load on a shared machine than wall time.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

TransferFunction named_tf(const std::string &name) {
  if (name == "sparse")
    return tf_from_points(
        {{0.0f, {0.0f, 0.0f, 0.0f, 0.0f}}, {0.25f, {0.9f, 0.6f, 0.4f, 0.0f}}, {1.0f, {1.0f, 1.0f, 0.95f, 0.6f}}},
        "sparse");
  if (name == "none") {  // every sample transparent: what a ray costs without samples
    TransferFunction tf = tf_preset("grayscale");
    for (auto &e : tf.table) e.a = 0.0f;
    return tf;
  }
  if (name == "dense")
    return tf_from_points(
        {{0.0f, {0.1f, 0.2f, 0.6f, 0.0f}}, {0.02f, {0.2f, 0.3f, 0.6f, 0.01f}}, {1.0f, {1.0f, 0.9f, 0.7f, 0.3f}}},
        "dense");
  return tf_preset(name);
}

struct Variant {
  const char *name;
  bool skip, gradient_volume, shading;
  float termination;
  const char *find = nullptr, *replace = nullptr;  // an edit of the shader source (--experiments)
  int cell_voxels = 0;                             // another macro cell size (--experiments)
  bool gradient32 = false;                         // an RGBA32F gradient volume (--experiments)
  bool half_volume = false;                        // an R16F volume texture where exact (--experiments)
  int group = 0;                                   // invocations per workgroup, 0: the default 64 (--experiments)
  // The voxels also in the tool's own texture or buffer, bound where the
  // edited shader reads them (--experiments): 0 none, else one of Extra.
  int extra = 0;
  bool own() const { return find || cell_voxels || gradient32 || half_volume || group || extra; }
};

// Trilinear interpolation written out over texelFetch: the eight voxels and
// seven lerps the sampler does, in the same clamp-to-edge convention.
// The plain specular term: pow and the half vector.
const char *kTodaySpecFind = "float spec = s * s;";
const char *kTodaySpec = "float spec = pow(abs(dot(n, normalize(l - view_dir))), 32.0);";

const char *kByHand =
    "vec3 xv = tex * vec3(textureSize(u_volume, 0)) - 0.5; ivec3 i0 = ivec3(floor(xv)); vec3 f = xv - vec3(i0);\n"
    "      ivec3 hi = textureSize(u_volume, 0) - 1; ivec3 a = clamp(i0, ivec3(0), hi), b = clamp(i0 + 1, ivec3(0), "
    "hi);\n"
    "      float v = mix(mix(mix(texelFetch(u_volume, a, 0).r, texelFetch(u_volume, ivec3(b.x, a.y, a.z), 0).r, f.x),\n"
    "                        mix(texelFetch(u_volume, ivec3(a.x, b.y, a.z), 0).r, texelFetch(u_volume, ivec3(b.x, b.y, "
    "a.z), 0).r, f.x), f.y),\n"
    "                    mix(mix(texelFetch(u_volume, ivec3(a.x, a.y, b.z), 0).r, texelFetch(u_volume, ivec3(b.x, a.y, "
    "b.z), 0).r, f.x),\n"
    "                        mix(texelFetch(u_volume, ivec3(a.x, b.y, b.z), 0).r, texelFetch(u_volume, b, 0).r, f.x), "
    "f.y), f.z);";

// The voxels in other forms for the fetch experiments, bound at units and
// bindings the raycaster leaves alone: a float storage buffer (binding 8,
// trilinear by hand) and 8- and 16-bit normalized textures (unit 5, value =
// min + unorm x (max - min)).
enum Extra { kNone = 0, kBuffer = 1, kUnorm8 = 2, kUnorm16 = 3 };

const char *kDeclareBuffer = "layout(std430, binding = 8) readonly buffer Vox { float vox[]; };\n";
const char *kFromBuffer =
    "ivec3 n = textureSize(u_volume, 0); vec3 xv = tex * vec3(n) - 0.5; ivec3 i0 = ivec3(floor(xv));\n"
    "      vec3 f = xv - vec3(i0); ivec3 a = clamp(i0, ivec3(0), n - 1), b = clamp(i0 + 1, ivec3(0), n - 1);\n"
    "      int sy = n.x, sz = n.x * n.y;\n"
    "      float v = mix(mix(mix(vox[a.z * sz + a.y * sy + a.x], vox[a.z * sz + a.y * sy + b.x], f.x),\n"
    "                        mix(vox[a.z * sz + b.y * sy + a.x], vox[a.z * sz + b.y * sy + b.x], f.x), f.y),\n"
    "                    mix(mix(vox[b.z * sz + a.y * sy + a.x], vox[b.z * sz + a.y * sy + b.x], f.x),\n"
    "                        mix(vox[b.z * sz + b.y * sy + a.x], vox[b.z * sz + b.y * sy + b.x], f.x), f.y), f.z);";
const char *kDeclareUnorm = "layout(binding = 5) uniform sampler3D u_volume_unorm;\nuniform vec2 u_unorm_range;\n";
const char *kFromUnorm = "float v = u_unorm_range.x + texture(u_volume_unorm, tex).r * u_unorm_range.y;";

struct ExtraVoxels {
  GlBuffer buffer;
  GlTexture unorm8, unorm16;
  void make(const Volume &v) {
    buffer = make_buffer();
    glNamedBufferData(buffer.get(), static_cast<GLsizeiptr>(v.data.size() * sizeof(float)), v.data.data(),
                      GL_STATIC_DRAW);
    const float lo = v.min_value, span = v.max_value > v.min_value ? v.max_value - v.min_value : 1.0f;
    std::vector<uint8_t> d8(v.data.size());
    std::vector<uint16_t> d16(v.data.size());
    for (size_t i = 0; i < v.data.size(); ++i) {
      const float u = std::isfinite(v.data[i]) ? std::clamp((v.data[i] - lo) / span, 0.0f, 1.0f) : 0.0f;
      d8[i] = static_cast<uint8_t>(std::lround(u * 255.0f));
      d16[i] = static_cast<uint16_t>(std::lround(u * 65535.0f));
    }
    auto tex = [&](GLenum format, GLenum type, const void *data) {
      GlTexture t = make_texture(GL_TEXTURE_3D);
      glTextureStorage3D(t.get(), 1, format, v.nx, v.ny, v.nz);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTextureSubImage3D(t.get(), 0, 0, 0, 0, v.nx, v.ny, v.nz, GL_RED, type, data);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
      for (GLenum p : {GL_TEXTURE_MIN_FILTER, GL_TEXTURE_MAG_FILTER}) glTextureParameteri(t.get(), p, GL_LINEAR);
      for (GLenum p : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(t.get(), p, GL_CLAMP_TO_EDGE);
      return t;
    };
    unorm8 = tex(GL_R8, GL_UNSIGNED_BYTE, d8.data());
    unorm16 = tex(GL_R16, GL_UNSIGNED_SHORT, d16.data());
    range = glm::vec2(lo, span);
  }
  glm::vec2 range{0.0f, 1.0f};
  // Binds what a variant's edited shader reads (before each of its casts).
  void bind(int extra) const {
    if (extra == kBuffer) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, buffer.get());
    if (extra == kUnorm8 || extra == kUnorm16) glBindTextureUnit(5, extra == kUnorm8 ? unorm8.get() : unorm16.get());
  }
};

}  // namespace

int main(int argc, char **argv) {
  std::string volumes, size = "1024x600", tfs = "sparse,dense";
  int repeat = 5;
  bool experiments = false;
  std::string save;
  for (int i = 1; i < argc; ++i) {
    auto next = [&](const char *name) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "render-sample-cost: %s needs a value\n", name);
        std::exit(2);
      }
      return argv[++i];
    };
    if (!std::strcmp(argv[i], "--volumes"))
      volumes = next("--volumes");
    else if (!std::strcmp(argv[i], "--size"))
      size = next("--size");
    else if (!std::strcmp(argv[i], "--repeat"))
      repeat = std::max(1, std::stoi(next("--repeat")));
    else if (!std::strcmp(argv[i], "--tf"))
      tfs = next("--tf");
    else if (!std::strcmp(argv[i], "--save"))
      save = next("--save");
    else if (!std::strcmp(argv[i], "--experiments"))
      experiments = true;
    else {
      std::fprintf(
          stderr,
          "usage: %s --volumes a,b [--size WxH] [--repeat N] [--tf sparse,dense,none] [--experiments] [--save DIR]\n",
          argv[0]);
      return 2;
    }
  }
  const auto wh = split_list(size, 'x');
  if (volumes.empty() || wh.size() != 2) {
    std::fprintf(stderr, "render-sample-cost: --volumes and a WxH --size needed\n");
    return 2;
  }
  const int w = std::stoi(wh[0]), h = std::stoi(wh[1]);
  std::vector<Variant> variants = {
      {"baseline: every sample, six reads, pow", false, false, true, 0.99f, kTodaySpecFind, kTodaySpec},
      {"all samples, differences", false, false, true, 0.99f},
      {"skip", true, false, true, 0.99f},
      {"gradient volume", false, true, true, 0.99f},
      {"skip + gradient volume", true, true, true, 0.99f},
      {"unshaded", false, false, false, 0.99f},
      {"unshaded + skip", true, false, false, 0.99f},
      {"skip (cells of 8 voxels) + gradient", true, true, true, 0.99f, nullptr, nullptr, 8},
      {"skip + gradient, termination 0.95", true, true, true, 0.95f},
      {"skip + gradient, termination 0.999", true, true, true, 0.999f},
  };
  if (experiments) {
    variants.push_back({"skip + gradient, no sample counter", true, true, true, 0.99f, "count_samples(samples);", ""});
    variants.push_back(
        {"skip + gradient, trilinear by hand", true, true, true, 0.99f, "float v = volume_value(tex);", kByHand});
    variants.push_back(
        {"unshaded, trilinear by hand", false, false, false, 0.99f, "float v = volume_value(tex);", kByHand});
    variants.push_back({"skip (cells of 16 voxels) + gradient", true, true, true, 0.99f, nullptr, nullptr, 16});
    variants.push_back({"skip + gradient volume in RGBA32F", true, true, true, 0.99f, nullptr, nullptr, 0, true});
    variants.push_back({"skip + gradient, R16F volume", true, true, true, 0.99f, nullptr, nullptr, 0, false, true});
    variants.push_back({"unshaded, R16F volume", false, false, false, 0.99f, nullptr, nullptr, 0, false, true});
    variants.push_back({"unshaded, trilinear from a storage buffer", false, false, false, 0.99f,
                        "float v = volume_value(tex);", kFromBuffer, 0, false, false, 0, kBuffer});
    variants.push_back({"unshaded, 8-bit unorm volume", false, false, false, 0.99f, "float v = volume_value(tex);",
                        kFromUnorm, 0, false, false, 0, kUnorm8});
    variants.push_back({"unshaded, 16-bit unorm volume", false, false, false, 0.99f, "float v = volume_value(tex);",
                        kFromUnorm, 0, false, false, 0, kUnorm16});
    for (int g : {32, 128, 256}) {
      static std::string names[3];
      std::string &n = names[g == 32 ? 0 : (g == 128 ? 1 : 2)];
      n = "skip + gradient, workgroups of " + std::to_string(g);
      variants.push_back({n.c_str(), true, true, true, 0.99f, nullptr, nullptr, 0, false, false, g});
    }
  }
  try {
    EglContext egl(-1);
    EglContext::ScopedCurrent current(egl);
    std::printf("# render-sample-cost\n\nDevice: %s. %dx%d, direct level-7 render, step 0.5 voxel, median of %d.\n\n",
                egl.description().c_str(), w, h, repeat);
    // Variants with a shader edit have a renderer of their own (its programs
    // compiled once); the others share one with the gradient volume and one
    // without (a budget of 0 frees it).
    ProgressiveRenderer base_renderer, fly_renderer;
    ProgressiveRenderer &r = base_renderer;
    r.resize(w, h);
    fly_renderer.resize(w, h);
    fly_renderer.raycaster().set_gradient_budget(0);
    std::vector<std::unique_ptr<ProgressiveRenderer>> edited(variants.size());
    for (size_t v = 0; v < variants.size(); ++v)
      if (variants[v].own()) {
        edited[v] = std::make_unique<ProgressiveRenderer>();
        edited[v]->resize(w, h);
        if (variants[v].cell_voxels) edited[v]->raycaster().set_skip_cell_voxels(variants[v].cell_voxels);
        edited[v]->raycaster().set_gradient_float32(variants[v].gradient32);
        edited[v]->raycaster().set_half_float_volume(variants[v].half_volume);
        if (variants[v].group) edited[v]->raycaster().set_cast_group_size(variants[v].group);
        if (!variants[v].find) continue;
        const std::string find = variants[v].find, repl = variants[v].replace;
        const int extra = variants[v].extra;
        const std::string declare = extra == kBuffer ? kDeclareBuffer : (extra ? kDeclareUnorm : "");
        if (variants[v].replace == std::string(kTodaySpec)) edited[v]->raycaster().set_power_by_squaring(false);
        // An edit of the value read replaces the gradient volume's read of it too.
        if (find == "float v = volume_value(tex);") edited[v]->raycaster().set_value_in_gradient(false);
        edited[v]->raycaster().set_variant_edit([find, repl, declare](const std::string &src) {
          std::string out = src;
          const size_t at = out.find(find);
          if (at == std::string::npos) throw std::runtime_error("edit not found: " + find);
          out.replace(at, find.size(), repl);
          return out.insert(out.find('\n') + 1, declare);
        });
      }
    std::vector<uint32_t> tasks;
    for (int y = 0; y < ((h + 7) / 8) * 8; ++y)
      for (int x = 0; x < ((w + 7) / 8) * 8; ++x)
        for (uint32_t p = 0; p < 4; ++p) tasks.push_back(pack_task(x, y, p));
    const std::vector<int8_t> levels(static_cast<size_t>(r.grid().block_count()), 7);
    ExtraVoxels extra;
    for (const std::string &file : split_list(volumes, ',')) {
      const Volume vol = load_volume(file);
      if (experiments) extra.make(vol);
      const auto t_up = std::chrono::steady_clock::now();
      r.set_volume(vol);  // includes the min/max grid
      glFinish();
      fly_renderer.set_volume(vol);
      for (auto &e : edited)
        if (e) e->set_volume(vol);
      const double upload_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_up).count();
      // The volume's derived data on their own: the min/max grid (CPU) and
      // the gradient volume (a compute dispatch), medians of three.
      std::vector<double> grid_ms, gradient_ms;
      for (int k = 0; k < 3; ++k) {
        auto t = std::chrono::steady_clock::now();
        const MinMaxGrid g = build_min_max_grid(vol);
        grid_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count());
        GradientVolume gv;
        t = std::chrono::steady_clock::now();
        gv.compute(r.raycaster().volume_texture(), glm::ivec3(vol.nx, vol.ny, vol.nz));
        glFinish();
        gradient_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count());
      }
      for (const std::string &tf_name : split_list(tfs, ',')) {
        r.set_transfer_function(named_tf(tf_name));
        fly_renderer.set_transfer_function(named_tf(tf_name));
        for (auto &e : edited)
          if (e) e->set_transfer_function(named_tf(tf_name));
        Scene scene;
        scene.window_low = vol.window_low;
        scene.window_high = vol.window_high;
        std::vector<std::vector<double>> times(variants.size()), cpu(variants.size());
        std::vector<uint64_t> samples(variants.size());
        std::vector<std::vector<uint8_t>> images(variants.size(), std::vector<uint8_t>(size_t(w) * h * 4));
        double grad_ms = 0.0;
        for (int rep = 0; rep <= repeat; ++rep)  // round 0 warms up (compiles, gradient volume)
          for (size_t v = 0; v < variants.size(); ++v) {
            const Variant &var = variants[v];
            ProgressiveRenderer &r = var.own() ? *edited[v] : (var.gradient_volume ? base_renderer : fly_renderer);
            r.raycaster().set_skipping(var.skip);
            if (var.own()) r.raycaster().set_gradient_budget(var.gradient_volume ? kDefaultGradientBudget : 0);
            Scene s = scene;
            s.features.shading = var.shading;
            s.termination = var.termination;
            const bool first_gradient = var.gradient_volume && !r.raycaster().has_gradient_volume();
            r.begin_frame(s);
            extra.bind(var.extra);
            if (rep == 0 && (var.extra == kUnorm8 || var.extra == kUnorm16)) {
              // The uniform of the edited program (it keeps it): compiled and
              // made current by a first cast, then set on it.
              r.raycaster().cast(tasks, s);
              GLint prog = 0;
              glGetIntegerv(GL_CURRENT_PROGRAM, &prog);
              glProgramUniform2f(static_cast<GLuint>(prog), glGetUniformLocation(prog, "u_unorm_range"), extra.range.x,
                                 extra.range.y);
            }
            const double c0 = cpu_seconds();
            const CastStats st = r.raycaster().cast(tasks, s);
            const double c1 = cpu_seconds() - c0;
            if (first_gradient) grad_ms = st.seconds * 1e3;  // includes the gradient volume's computation
            if (rep == 0) {
              r.raycaster().resolve(levels, s, images[v].data());
              samples[v] = st.samples;
              continue;
            }
            times[v].push_back(st.seconds);
            cpu[v].push_back(c1);
          }
        std::printf("## %s (%dx%dx%d), %s transfer function\n\n", file.c_str(), vol.nx, vol.ny, vol.nz,
                    tf_name.c_str());
        const glm::ivec3 c = r.raycaster().skip_map().cells();
        std::printf(
            "Volume upload with its min/max grid %.0f ms (the grid alone %.1f ms); the gradient volume %.1f ms "
            "(first cast with it, made in it, %.0f ms); %zu of %zu cells (%d^3 voxels) empty.\n\n",
            upload_ms, median(grid_ms), median(gradient_ms), grad_ms, r.raycaster().skip_map().empty_cells(),
            size_t(c.x) * c.y * c.z, r.raycaster().skip_map().cell_voxels());
        std::printf(
            "| variant | ms | ratio to baseline | CPU ms | CPU ratio | Msamples | CPU ns/sample | PSNR vs baseline "
            "(dB) | PSNR vs unshaded (dB) |\n|---|---|---|---|---|---|---|---|---|\n");
        const double base = median(times[0]), base_cpu = median(cpu[0]);
        for (size_t v = 0; v < variants.size(); ++v) {
          const double t = median(times[v]), c = median(cpu[v]);
          // Unshaded variants also against the unshaded render (variants[5]).
          const std::string against_unshaded =
              variants[v].shading ? "-" : std::to_string(std::round(psnr(images[v], images[5]) * 10) / 10).substr(0, 5);
          std::printf("| %s | %.0f | %.2f | %.0f | %.2f | %.1f | %.1f | %.1f | %s |\n", variants[v].name, t * 1e3,
                      t / base, c * 1e3, c / base_cpu, samples[v] / 1e6, samples[v] ? c * 1e9 / samples[v] : 0.0,
                      psnr(images[v], images[0]), against_unshaded.c_str());
        }
        std::printf("\n");
        std::fflush(stdout);
        if (!save.empty()) {  // the baseline's and the default's (skip + gradient volume) images, as PPM
          const std::string stem = save + "/" + file.substr(file.find_last_of('/') + 1) + "-" + tf_name;
          for (size_t v : {size_t(0), size_t(4)}) {  // variants[4]: skip + gradient volume
            std::ofstream out(stem + (v == 0 ? "-baseline.ppm" : "-default.ppm"), std::ios::binary);
            out << "P6\n" << w << " " << h << "\n255\n";
            for (size_t i = 0; i < images[v].size(); i += 4)
              out.write(reinterpret_cast<const char *>(&images[v][i]), 3);
          }
        }
      }
    }
  } catch (const std::exception &e) {
    std::fprintf(stderr, "render-sample-cost: %s\n", e.what());
    return 1;
  }
  return 0;
}
