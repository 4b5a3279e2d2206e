// SPDX-License-Identifier: LGPL-2.1-or-later
// render-bench peer: the time of a full level-7 render by volraysrc's renderer
// against VTK 9's vtkGPUVolumeRayCastMapper and vtkFixedPointVolumeRayCastMapper,
// in one run, on the same inputs, with the three images side by side.
//
// For each volume x transfer function x frame size:
//   1. volraysrc's renderer renders the scene as volraysrc does with
//      frame-time=0 (begin_frame, refine to level 7, resolve), and as one direct
//      level-7 cast; --warmup runs first, then --repeat timed runs of each,
//      round-robin; medians.
//   2. The voxels as the renderer got them (float, after the loader's scaling
//      and NaN policy), the 256-entry transfer function table and every scene
//      parameter go to vtk_peer.py as a raw file and a JSON file; it renders the
//      same scene with each VTK mapper (warm-up, then --repeat timed renders,
//      medians), writes the images, the PSNR of each against volraysrc's image
//      and a side-by-side PNG.  It runs under xvfb-run when DISPLAY is unset.
// The equivalences (camera, box, opacity per unit length, step, shading) are
// set up in write_case_params() and vtk_peer.py; docs/results/render-peers.md
// says where the renderers still differ.  Wall times and, beside them, each
// renderer's process CPU time per render (all its threads: llvmpipe's, the
// fixed-point mapper's), which other load on a shared machine moves less.
// Markdown on stdout, --json for tools.
#include "tools/render-bench/peer_bench.h"

#include "tools/render-bench/bench_stats.h"

#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "render/egl_context.h"
#include "render/io/datasets.h"
#include "render/io/transfer_function.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "tools/common/cli.h"
#include "tools/common/json_writer.h"
#include "tools/common/png_write.h"

#ifndef RENDER_BENCH_PEER_SCRIPT
#define RENDER_BENCH_PEER_SCRIPT "vtk_peer.py"
#endif

namespace balance {

namespace {

namespace fs = std::filesystem;

constexpr int kSkip = 77;  // the exit status meson and automake read as "skipped"

struct PeerOptions {
  std::string volumes = "marschner-lobb";
  std::string sizes = "1024x600,256x150";
  std::string tfs = "sparse,dense";
  std::string mappers = "gpu,fixed";
  double step = 0.5;
  bool shading = true;
  OrbitCamera camera;
  int repeat = 5, warmup = 1, threads = 0, volume_size = 64, device = -1;
  std::string out_dir = "render-peer-out";
  std::string json_path;
  std::string python, script = RENDER_BENCH_PEER_SCRIPT;
};

struct PeerResult {
  std::string mapper;
  double seconds = NAN, psnr = NAN, nonblank = NAN, cpu_s = NAN;
};

struct CaseResult {
  std::string volume, tf, image;
  int width = 0, height = 0;
  double refine_s = 0, direct_s = 0, nonblank = NAN;
  double refine_cpu_s = NAN;  // the frame-time=0 render's process CPU time (llvmpipe's threads included)
  std::vector<PeerResult> peers;
};

double median(std::vector<double> v) { return bench_median(std::move(v), NAN); }

std::string shell_quote(const std::string &s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs a shell command; its exit status (128 + signal when killed).
int run_shell(const std::string &cmd) {
  const int st = std::system(cmd.c_str());
  if (st == -1) return 127;
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  return WIFSIGNALED(st) ? 128 + WTERMSIG(st) : 1;
}

std::string default_python() {
  // Debian's python3-vtk9 is installed for the system interpreter; a python3
  // first on PATH (pyenv, a venv) may not see it.
  return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

}  // namespace

// The two transfer functions of the comparison, over the value window:
// "sparse" is transparent up to a quarter of the window, then ramps to 0.6
// (the surfaces of the head); "dense" is faint from 3 % of the window on
// (above the noise of an MRI's air), so rays cross most of the head and see
// its inside.  Any preset name or control-point file works too.
TransferFunction peer_tf(const std::string &name) {
  if (name == "sparse")
    return tf_from_points({{0.0f, {0.0f, 0.0f, 0.0f, 0.0f}},
                           {0.25f, {0.55f, 0.25f, 0.15f, 0.0f}},
                           {0.6f, {0.9f, 0.7f, 0.55f, 0.36f}},
                           {1.0f, {1.0f, 1.0f, 0.95f, 0.6f}}},
                          "sparse");
  if (name == "dense")
    return tf_from_points({{0.0f, {0.0f, 0.0f, 0.0f, 0.0f}},
                           {0.03f, {0.3f, 0.1f, 0.05f, 0.0f}},
                           {0.04f, {0.4f, 0.15f, 0.1f, 0.002f}},
                           {0.3f, {0.8f, 0.5f, 0.3f, 0.01f}},
                           {1.0f, {1.0f, 1.0f, 0.95f, 0.05f}}},
                          "dense");
  if (fs::exists(name)) return tf_load(name);
  return tf_preset(name);
}

std::string stem_of(const std::string &item) {
  std::string s = fs::path(item).filename().string();
  for (const char *ext : {".gz", ".nii", ".nhdr", ".nrrd", ".raw", ".hdr"})
    if (s.size() > std::strlen(ext) && s.compare(s.size() - std::strlen(ext), std::string::npos, ext) == 0)
      s.resize(s.size() - std::strlen(ext));
  return s;
}

namespace {

Volume load_item(const std::string &item, int volume_size) {
  if (!fs::exists(item)) {
    const auto names = dataset_names();
    if (std::find(names.begin(), names.end(), item) != names.end()) return make_dataset(item, volume_size);
  }
  return load_volume(item);
}

// The renderer's world box (render/raycaster.cpp, set_geometry): the physical
// extent dims x spacing scaled so its largest side is 1, centred at the origin;
// the texture spans the box, so voxel i's centre is at -half + (i + 0.5) voxel.
struct WorldGeometry {
  glm::dvec3 half, voxel;
  double voxel_min = 1;  // the length the TF's opacity refers to, and the step's unit
};

WorldGeometry world_geometry(const Volume &v) {
  const glm::dvec3 dims(v.nx, v.ny, v.nz);
  const glm::dvec3 extent = dims * glm::max(glm::dvec3(v.spacing), glm::dvec3(1e-12));
  const double largest = std::max(extent.x, std::max(extent.y, extent.z));
  WorldGeometry g;
  g.half = 0.5 * extent / largest;
  g.voxel = 2.0 * g.half / dims;
  g.voxel_min = std::min(g.voxel.x, std::min(g.voxel.y, g.voxel.z));
  return g;
}

void write_binary(const std::string &path, const void *data, size_t bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(static_cast<const char *>(data), std::streamsize(bytes));
  if (!f) throw std::runtime_error("cannot write " + path);
}

void write_vec(JsonWriter &w, const char *key, const glm::dvec3 &v) {
  w.key(key).begin_array(true).value(v.x).value(v.y).value(v.z).end_array();
}

// Everything vtk_peer.py needs to render the scene volraysrc rendered.
void write_case_params(const std::string &path, const PeerOptions &o, const Volume &v, const std::string &raw,
                       const TransferFunction &tf, const Scene &scene, int w, int h, const std::string &prefix,
                       const std::string &reference, const std::string &results) {
  const WorldGeometry g = world_geometry(v);
  const CameraFrame cam = camera_frame(scene.camera, w, h);
  std::ostringstream s;
  JsonWriter j(s);
  j.begin_object();
  j.key("volume").begin_object();
  j.field("raw", raw).field("nx", v.nx).field("ny", v.ny).field("nz", v.nz);
  write_vec(j, "spacing", g.voxel);
  write_vec(j, "origin", -g.half + 0.5 * g.voxel);
  j.end_object();
  j.key("window").begin_array(true).value(double(scene.window_low)).value(double(scene.window_high)).end_array();
  j.key("tf").begin_array();
  for (const glm::vec4 &e : tf.table)
    j.begin_array(true).value(double(e.r)).value(double(e.g)).value(double(e.b)).value(double(e.a)).end_array();
  j.end_array();
  j.field("step_world", scene.step_voxels * g.voxel_min).field("unit_distance", g.voxel_min);
  // render/shaders/shade_phong.glsl: rgb (0.3 + 0.7 |n.l|) + 0.25 |n.h|^32, headlight.
  j.field("shading", scene.features.shading)
      .field("ambient", 0.3)
      .field("diffuse", 0.7)
      .field("specular", 0.25)
      .field("specular_power", 32.0);
  j.key("camera").begin_object();
  write_vec(j, "position", glm::dvec3(cam.eye));
  write_vec(j, "focal_point", glm::dvec3(0.0));
  write_vec(j, "view_up", glm::dvec3(cam.rotation[1]));
  j.field("view_angle", scene.camera.fov);
  j.end_object();
  j.field("width", w).field("height", h);
  j.field("repeat", o.repeat).field("warmup", o.warmup).field("threads", o.threads);
  j.key("mappers").begin_array(true);
  for (const std::string &m : split_list(o.mappers, ',')) j.value(m);
  j.end_array();
  j.field("reference_rgba", reference).field("out_prefix", prefix).field("results", results);
  j.end_object();
  write_text_file(path, s.str() + "\n");
}

// vtk_peer.py's result lines: "result MAPPER SECONDS PSNR NONBLANK",
// "reference NONBLANK", "info KEY VALUE...".
void read_results(const std::string &path, CaseResult &c, std::string &info) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("vtk_peer.py wrote no results (" + path + ")");
  std::string line;
  while (std::getline(f, line)) {
    std::istringstream ls(line);
    std::string kind;
    ls >> kind;
    if (kind == "result") {
      PeerResult r;
      ls >> r.mapper >> r.seconds >> r.psnr >> r.nonblank;
      if (!(ls >> r.cpu_s)) r.cpu_s = NAN;
      c.peers.push_back(r);
    } else if (kind == "reference") {
      ls >> c.nonblank;
    } else if (kind == "info") {
      const std::string text = line.substr(std::min(line.size(), size_t(5))) + "\n";
      if (info.find(text) == std::string::npos) info += text;  // the same for every case
    }
  }
}

const PeerResult *find_peer(const CaseResult &c, const std::string &mapper) {
  for (const PeerResult &p : c.peers)
    if (p.mapper == mapper) return &p;
  return nullptr;
}

std::string fmt(double v, const char *f) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

void print_table(const std::vector<CaseResult> &cases, const std::vector<std::string> &mappers) {
  std::printf("| volume | size | TF | volraysrc frame-time=0 (s) | direct cast (s) |");
  for (const std::string &m : mappers) std::printf(" VTK %s (s) |", m.c_str());
  for (const std::string &m : mappers) std::printf(" volraysrc / %s |", m.c_str());
  for (const std::string &m : mappers) std::printf(" PSNR %s (dB) |", m.c_str());
  std::printf(" volraysrc CPU (s) |");
  for (const std::string &m : mappers) std::printf(" VTK %s CPU (s) |", m.c_str());
  for (const std::string &m : mappers) std::printf(" CPU volraysrc / %s |", m.c_str());
  std::printf("\n|---|---|---|---|---|---|");
  for (size_t i = 0; i < 5 * mappers.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (const CaseResult &c : cases) {
    std::printf("| %s | %dx%d | %s | %.3f | %.3f |", c.volume.c_str(), c.width, c.height, c.tf.c_str(), c.refine_s,
                c.direct_s);
    for (const std::string &m : mappers) {
      const PeerResult *p = find_peer(c, m);
      std::printf(" %s |", fmt(p ? p->seconds : NAN, "%.3f").c_str());
    }
    for (const std::string &m : mappers) {
      const PeerResult *p = find_peer(c, m);
      std::printf(" %s |", fmt(p ? c.refine_s / p->seconds : NAN, "%.2f").c_str());
    }
    for (const std::string &m : mappers) {
      const PeerResult *p = find_peer(c, m);
      std::printf(" %s |", fmt(p ? p->psnr : NAN, "%.1f").c_str());
    }
    std::printf(" %s |", fmt(c.refine_cpu_s, "%.3f").c_str());
    for (const std::string &m : mappers) {
      const PeerResult *p = find_peer(c, m);
      std::printf(" %s |", fmt(p ? p->cpu_s : NAN, "%.3f").c_str());
    }
    for (const std::string &m : mappers) {
      const PeerResult *p = find_peer(c, m);
      std::printf(" %s |", fmt(p ? c.refine_cpu_s / p->cpu_s : NAN, "%.2f").c_str());
    }
    std::printf("\n");
  }
}

void write_json(const std::string &path, const std::string &device, const std::string &info,
                const std::vector<CaseResult> &cases) {
  std::ostringstream s;
  JsonWriter j(s);
  j.begin_object().field("device", device).field("peer_info", info);
  j.key("cases").begin_array();
  for (const CaseResult &c : cases) {
    j.begin_object().field("volume", c.volume).field("tf", c.tf).field("width", c.width).field("height", c.height);
    j.field("refine_s", c.refine_s).field("direct_s", c.direct_s).field("nonblank", c.nonblank);
    if (std::isfinite(c.refine_cpu_s)) j.field("refine_cpu_s", c.refine_cpu_s);
    j.field("side_by_side", c.image);
    j.key("peers").begin_array();
    for (const PeerResult &p : c.peers)
      j.begin_object(true)
          .field("mapper", p.mapper)
          .field("seconds", p.seconds)
          .field("psnr", p.psnr)
          .field("nonblank", p.nonblank)
          .field("cpu_s", std::isfinite(p.cpu_s) ? p.cpu_s : -1.0)  // -1: not reported
          .end_object();
    j.end_array().end_object();
  }
  j.end_array().end_object();
  write_text_file(path, s.str() + "\n");
}

bool parse_options(int argc, char **argv, PeerOptions &o) {
  for (int i = 1; i < argc; ++i) {
    auto next = [&](const char *name) -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(std::string(name) + " needs a value");
      return argv[++i];
    };
    const std::string a = argv[i];
    if (a == "--volumes")
      o.volumes = next("--volumes");
    else if (a == "--sizes")
      o.sizes = next("--sizes");
    else if (a == "--tfs")
      o.tfs = next("--tfs");
    else if (a == "--mappers")
      o.mappers = next("--mappers");
    else if (a == "--step")
      o.step = std::stod(next("--step"));
    else if (a == "--shading") {
      const std::string v = next("--shading");
      if (v != "on" && v != "off") throw std::invalid_argument("--shading takes on or off");
      o.shading = v == "on";
    } else if (a == "--camera") {
      const auto p = split_list(next("--camera"), ',');
      if (p.size() != 4) throw std::invalid_argument("--camera takes AZIMUTH,ELEVATION,DISTANCE,FOV");
      o.camera = {std::stod(p[0]), std::stod(p[1]), std::stod(p[2]), std::stod(p[3])};
    } else if (a == "--repeat")
      o.repeat = std::max(1, std::stoi(next("--repeat")));
    else if (a == "--warmup")
      o.warmup = std::max(0, std::stoi(next("--warmup")));
    else if (a == "--threads")
      o.threads = std::max(0, std::stoi(next("--threads")));
    else if (a == "--volume-size")
      o.volume_size = std::stoi(next("--volume-size"));
    else if (a == "--device")
      o.device = std::stoi(next("--device"));
    else if (a == "--out-dir")
      o.out_dir = next("--out-dir");
    else if (a == "--json")
      o.json_path = next("--json");
    else if (a == "--python")
      o.python = next("--python");
    else if (a == "--script")
      o.script = next("--script");
    else if (a == "--help" || a == "-h") {
      std::fputs(peer_bench_usage(), stdout);
      return false;
    } else
      throw std::invalid_argument("unknown option " + a);
  }
  if (o.python.empty()) o.python = default_python();
  return true;
}

// The volraysrc side of one case: medians of the frame-time=0 render and of
// the direct cast, and the final image (RGBA8, top row first).
void time_volraysrc(ProgressiveRenderer &r, const Scene &scene, int repeat, int warmup, CaseResult &c,
                    std::vector<uint8_t> &image) {
  using clock = std::chrono::steady_clock;
  const int w = r.grid().width(), h = r.grid().height();
  std::vector<uint32_t> tasks;
  for (int y = 0; y < ((h + 7) / 8) * 8; ++y)
    for (int x = 0; x < ((w + 7) / 8) * 8; ++x)
      for (uint32_t p = 0; p < 4; ++p) tasks.push_back(pack_task(x, y, p));
  image.assign(size_t(w) * h * 4, 0);
  std::vector<double> cpu;
  auto refine = [&] {
    timespec c0{}, c1{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
    const auto t0 = clock::now();
    r.begin_frame(scene);
    r.refine_within(0.0);
    r.resolve(image.data());
    const double s = std::chrono::duration<double>(clock::now() - t0).count();
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
    cpu.push_back((c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec));
    return s;
  };
  uint64_t samples = 0;
  auto direct = [&] {
    r.begin_frame(scene);
    const CastStats st = r.raycaster().cast(tasks, scene);
    samples = st.samples;
    return st.seconds;
  };
  for (int k = 0; k < warmup; ++k) refine(), direct();
  cpu.clear();
  std::vector<double> tr, td;
  for (int k = 0; k < repeat; ++k) {
    tr.push_back(refine());
    td.push_back(direct());
  }
  c.refine_s = median(tr);
  c.direct_s = median(td);
  c.refine_cpu_s = median(cpu);
  std::fprintf(stderr, "render-bench peer: direct cast %.3f s, %.2f M samples (%zu ray passes)\n", c.direct_s,
               samples * 1e-6, tasks.size());
  refine();  // leaves the frame-time=0 image in `image`
}

}  // namespace

const char *peer_bench_usage() {
  return "render-bench peer: volraysrc's renderer against VTK's GPU and fixed-point volume mappers\n"
         "  --volumes A,B      volume files or built-in dataset names (default marschner-lobb)\n"
         "  --sizes WxH,...    frame sizes (default 1024x600,256x150)\n"
         "  --tfs a,b          transfer functions: sparse, dense, a preset or a file (default sparse,dense)\n"
         "  --mappers gpu,fixed  VTK mappers to run (default both)\n"
         "  --step S           ray step in voxels (default 0.5)\n"
         "  --shading on|off   Blinn-Phong shading (default on)\n"
         "  --camera AZ,EL,DIST,FOV  orbit camera as volraysrc's properties (default 30,20,2.2,35)\n"
         "  --repeat N         timed renders per renderer, medians (default 5)\n"
         "  --warmup N         untimed renders first (default 1; VTK at least 1)\n"
         "  --threads N        vtkFixedPointVolumeRayCastMapper threads (default: VTK's, one per core)\n"
         "  --volume-size N    edge of built-in datasets (default 64)\n"
         "  --device N         EGL device for volraysrc's renderer (default -1: the default display)\n"
         "  --out-dir DIR      images and intermediate files (default render-peer-out)\n"
         "  --json FILE        the results as JSON too\n"
         "  --python PY        interpreter with python3-vtk9 (default /usr/bin/python3)\n"
         "  --script PATH      vtk_peer.py (default: the one in the source tree)\n"
         "Runs vtk_peer.py under xvfb-run when DISPLAY is unset.  Exits 77 when VTK or a display is missing.\n";
}

int run_peer_bench(int argc, char **argv) {
  PeerOptions o;
  try {
    if (!parse_options(argc, argv, o)) return 0;
  } catch (const std::exception &e) {
    std::fprintf(stderr, "render-bench peer: %s\n%s", e.what(), peer_bench_usage());
    return 2;
  }
  if (run_shell(shell_quote(o.python) + " -c 'import vtkmodules.vtkRenderingVolumeOpenGL2' >/dev/null 2>&1") != 0) {
    std::fprintf(stderr, "render-bench peer: %s cannot import VTK (install python3-vtk9: tools/deps.sh)\n",
                 o.python.c_str());
    return kSkip;
  }
  std::string wrapper;
  const char *display = std::getenv("DISPLAY");
  if (!display || !*display) {
    if (run_shell("command -v xvfb-run >/dev/null 2>&1") != 0) {
      std::fprintf(stderr, "render-bench peer: no DISPLAY and no xvfb-run (install xvfb: tools/deps.sh)\n");
      return kSkip;
    }
    // -a picks a free display number; the screen is larger than any frame
    // size here, though the renders are off screen.
    wrapper = "xvfb-run -a -s '-screen 0 2048x1536x24' ";
  }
  try {
    fs::create_directories(o.out_dir);
    EglContext egl(o.device);
    EglContext::ScopedCurrent current(egl);
    ProgressiveRenderer r;
    std::vector<CaseResult> cases;
    std::string info;
    for (const std::string &item : split_list(o.volumes, ',')) {
      const Volume vol = load_item(item, o.volume_size);
      const std::string vname = stem_of(item);
      const std::string raw = o.out_dir + "/" + vname + ".f32";
      write_binary(raw, vol.data.data(), vol.data.size() * sizeof(float));
      r.set_volume(vol);
      for (const std::string &tfname : split_list(o.tfs, ',')) {
        const TransferFunction tf = peer_tf(tfname);
        r.set_transfer_function(tf);
        for (const std::string &sz : split_list(o.sizes, ',')) {
          const auto wh = split_list(sz, 'x');
          if (wh.size() != 2) throw std::runtime_error("bad size " + sz);
          const int w = std::stoi(wh[0]), h = std::stoi(wh[1]);
          r.resize(w, h);
          Scene scene;
          scene.camera = o.camera;
          scene.window_low = vol.window_low;
          scene.window_high = vol.window_high;
          scene.features.shading = o.shading;
          scene.step_voxels = o.step;
          CaseResult c;
          c.volume = vname;
          c.tf = fs::path(tfname).stem().string();
          c.width = w;
          c.height = h;
          std::vector<uint8_t> image;
          time_volraysrc(r, scene, o.repeat, o.warmup, c, image);

          const std::string prefix = o.out_dir + "/" + vname + "-" + c.tf + "-" + sz;
          const std::string reference = prefix + "-volraysrc.rgba";
          write_binary(reference, image.data(), image.size());
          write_png(prefix + "-volraysrc.png", image.data(), w, h, 4);
          const std::string params = prefix + ".json", results = prefix + ".results";
          fs::remove(results);
          write_case_params(params, o, vol, raw, tf, scene, w, h, prefix, reference, results);
          std::fprintf(stderr, "render-bench peer: %s: volraysrc %.3f s, running VTK\n", prefix.c_str(), c.refine_s);
          const int rc = run_shell(wrapper + shell_quote(o.python) + " " + shell_quote(o.script) + " --params " +
                                   shell_quote(params));
          if (rc != 0) throw std::runtime_error("vtk_peer.py failed (exit " + std::to_string(rc) + ")");
          read_results(results, c, info);
          c.image = prefix + "-side.png";
          cases.push_back(c);
        }
      }
    }
    std::printf(
        "# render-bench peer\n\nvolraysrc's renderer: %s.\n%sStep %.2f voxel, shading %s, camera %g,%g,%g,%g; "
        "median of %d renders after %d warm-up.  Times in seconds; volraysrc / X > 1: X is faster.\n\n",
        egl.description().c_str(), info.c_str(), o.step, o.shading ? "on" : "off", o.camera.azimuth, o.camera.elevation,
        o.camera.distance, o.camera.fov, o.repeat, o.warmup);
    print_table(cases, split_list(o.mappers, ','));
    if (!o.json_path.empty()) write_json(o.json_path, egl.description(), info, cases);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "render-bench peer: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace balance
