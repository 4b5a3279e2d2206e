// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/volraysrc_settings.h"

#include <cmath>
#include <vector>

#include "render/io/datasets.h"
#include "render/io/volume.h"

GST_DEBUG_CATEGORY_EXTERN(gst_volray_src_debug);
#define GST_CAT_DEFAULT gst_volray_src_debug

namespace balance {

VolraySrcSettings::VolraySrcSettings() {
  dataset = DEFAULT_DATASET;
  dataset_size = DEFAULT_DATASET_SIZE;
  timestep = DEFAULT_TIMESTEP;
  window_min = window_max = DEFAULT_WINDOW;
  transfer_function = DEFAULT_TRANSFER_FUNCTION;
  features.shading = DEFAULT_SHADING;
  features.jitter = DEFAULT_JITTER;
  step = DEFAULT_STEP;
  background = DEFAULT_BACKGROUND;
}

namespace {

// A GEnum registered once from names the render library owns; nick = name.
// `aliases` are further nicks of those values (the spellings a string property
// took before), listed after them so that a value reads back as its own name.
GType register_enum(const char *type_name, const std::vector<std::string> &names, const char *what,
                    const std::vector<std::pair<std::string, gint>> &aliases = {}) {
  const size_t n = names.size() + aliases.size();
  auto *values = new GEnumValue[n + 1];  // GLib keeps them for the process
  for (size_t i = 0; i < names.size(); ++i) {
    values[i].value = static_cast<gint>(i);
    values[i].value_nick = g_intern_string(names[i].c_str());
    values[i].value_name = g_intern_string((std::string(what) + " " + names[i]).c_str());
  }
  for (size_t k = 0; k < aliases.size(); ++k) {
    GEnumValue &e = values[names.size() + k];
    e.value = aliases[k].second;
    e.value_nick = g_intern_string(aliases[k].first.c_str());
    e.value_name = g_intern_string((std::string(what) + " " + names[static_cast<size_t>(aliases[k].second)] +
                                    " (also spelt " + aliases[k].first + ")")
                                       .c_str());
  }
  values[n] = {0, nullptr, nullptr};
  return g_enum_register_static(type_name, values);
}

constexpr VoxelType kVoxelTypes[] = {VoxelType::u8,  VoxelType::i8,  VoxelType::u16, VoxelType::i16,
                                     VoxelType::u32, VoxelType::i32, VoxelType::f32, VoxelType::f64};

// dataset: the enum's nick is the name SceneSettings keeps.
bool set_dataset(VolraySrcSettings &s, const GValue *v) {
  const auto names = dataset_names();
  const gint i = g_value_get_enum(v);
  if (i < 0 || static_cast<size_t>(i) >= names.size()) return false;
  s.dataset = names[static_cast<size_t>(i)];
  return true;
}
void get_dataset(const VolraySrcSettings &s, GValue *v) {
  const auto names = dataset_names();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == s.dataset) g_value_set_enum(v, static_cast<gint>(i));
}

bool set_raw_type(VolraySrcSettings &s, const GValue *v) {
  const gint i = g_value_get_enum(v);
  if (i < 0 || static_cast<size_t>(i) >= G_N_ELEMENTS(kVoxelTypes)) return false;
  s.raw.type = kVoxelTypes[i];
  return true;
}
void get_raw_type(const VolraySrcSettings &s, GValue *v) {
  for (size_t i = 0; i < G_N_ELEMENTS(kVoxelTypes); ++i)
    if (kVoxelTypes[i] == s.raw.type) g_value_set_enum(v, static_cast<gint>(i));
}

// The components of a GstVolrayVector; false unless exactly `n` finite ones.
bool array_values(const GValue *v, guint n, std::vector<double> &out) {
  out = volray_vector_values(v);
  if (out.size() != n) return false;
  for (double d : out)
    if (!std::isfinite(d)) return false;
  return true;
}
void set_array(GValue *v, std::initializer_list<double> values) { volray_vector_set(v, std::vector<double>(values)); }

bool set_raw_spacing(VolraySrcSettings &s, const GValue *v) {
  std::vector<double> f;
  if (!array_values(v, 3, f) || f[0] <= 0 || f[1] <= 0 || f[2] <= 0) {
    GST_WARNING("raw-spacing must be three positive numbers <x, y, z>");
    return false;
  }
  s.raw.spacing = glm::vec3(f[0], f[1], f[2]);
  return true;
}
void get_raw_spacing(const VolraySrcSettings &s, GValue *v) {
  set_array(v, {s.raw.spacing.x, s.raw.spacing.y, s.raw.spacing.z});
}

// clip-box: an empty array clips nothing; six numbers are lo and hi corners.
bool set_clip_box(VolraySrcSettings &s, const GValue *v) {
  std::vector<double> f;
  if (volray_vector_values(v).empty()) {
    s.features.clip = false;
    return true;
  }
  if (!array_values(v, 6, f) || !(f[0] < f[3] && f[1] < f[4] && f[2] < f[5])) {
    GST_WARNING("clip-box must be <x0, y0, z0, x1, y1, z1> with x0<x1, y0<y1, z0<z1; keeping the previous box");
    return false;
  }
  s.clip_lo = glm::clamp(glm::vec3(f[0], f[1], f[2]), 0.0f, 1.0f);
  s.clip_hi = glm::clamp(glm::vec3(f[3], f[4], f[5]), 0.0f, 1.0f);
  s.features.clip = true;
  return true;
}
void get_clip_box(const VolraySrcSettings &s, GValue *v) {
  if (!s.features.clip) return set_array(v, {});
  set_array(v, {s.clip_lo.x, s.clip_lo.y, s.clip_lo.z, s.clip_hi.x, s.clip_hi.y, s.clip_hi.z});
}

using Row = VolraySrcRow;
using S = VolraySrcSettings;
#define FIELD(type, member) VOLRAY_PROP_FIELD(S, type, member)
constexpr bool kLive = true, kReady = false;     // changeable while PLAYING, or up to READY
constexpr bool kFrame = true, kNoFrame = false;  // a change asks for a new frame

}  // namespace

GType volray_dataset_get_type() {
  static GType type = 0;
  if (g_once_init_enter(&type))
    g_once_init_leave(&type, register_enum("GstVolrayDataset", dataset_names(), "Built-in dataset"));
  return type;
}

GType volray_raw_type_get_type() {
  static GType type = 0;
  if (g_once_init_enter(&type)) {
    std::vector<std::string> names;
    for (VoxelType t : kVoxelTypes) names.emplace_back(voxel_type_name(t));
    // uint8, float, short, ...: the other spellings the file readers accept.
    std::vector<std::pair<std::string, gint>> aliases;
    for (const VoxelTypeSpelling &s : voxel_type_spellings()) {
      if (s.name == std::string(voxel_type_name(s.type))) continue;
      for (size_t i = 0; i < G_N_ELEMENTS(kVoxelTypes); ++i)
        if (kVoxelTypes[i] == s.type) aliases.emplace_back(s.name, static_cast<gint>(i));
    }
    g_once_init_leave(&type, register_enum("GstVolrayRawType", names, "Samples of type", aliases));
  }
  return type;
}

GType volray_request_protocol_get_type() {
  static GType type = 0;
  static const GEnumValue values[] = {{GST_VOLRAY_REQUEST_UDP, "One request per UDP datagram", "udp"},
                                      {GST_VOLRAY_REQUEST_TCP, "Requests back to back on TCP connections", "tcp"},
                                      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type)) g_once_init_leave(&type, g_enum_register_static("GstVolrayRequestProtocol", values));
  return type;
}

const VolraySrcRow kVolraySrcRows[] = {
    Row{PROP_LOCATION, "location", "Location",
        "Volume file (.nii, .nii.gz, .nrrd, .nhdr, .raw, .dcm) or a directory holding one DICOM series; a %d in "
        "the name loads a time series. Unset: the built-in dataset",
        PropKind::String, kReady, kFrame}
        .string(DEFAULT_LOCATION)
        .at(FIELD(std::string, location)),
    Row{PROP_DATASET, "dataset", "Dataset", "Built-in procedural dataset used when location is unset", PropKind::Enum,
        kReady, kFrame}
        .enumerated(volray_dataset_get_type, 0)
        .convert(set_dataset, get_dataset),
    Row{PROP_DATASET_SIZE, "dataset-size", "Dataset size", "Edge length in voxels of the built-in dataset",
        PropKind::Int, kReady, kFrame}
        .ints(4, 1024, DEFAULT_DATASET_SIZE)
        .at(FIELD(int, dataset_size)),
    Row{PROP_RAW_WIDTH, "raw-width", "Raw width", "X size of a headerless .raw volume (voxels)", PropKind::Int, kReady,
        kFrame}
        .ints(0, 65535, 0)
        .at(FIELD(int, raw.nx)),
    Row{PROP_RAW_HEIGHT, "raw-height", "Raw height", "Y size of a headerless .raw volume (voxels)", PropKind::Int,
        kReady, kFrame}
        .ints(0, 65535, 0)
        .at(FIELD(int, raw.ny)),
    Row{PROP_RAW_DEPTH, "raw-depth", "Raw depth", "Z size of a headerless .raw volume (voxels)", PropKind::Int, kReady,
        kFrame}
        .ints(0, 65535, 0)
        .at(FIELD(int, raw.nz)),
    Row{PROP_RAW_TYPE, "raw-type", "Raw type", "Sample type of a headerless .raw volume", PropKind::Enum, kReady,
        kFrame}
        .enumerated(volray_raw_type_get_type, 0)
        .convert(set_raw_type, get_raw_type),
    Row{PROP_RAW_BIG_ENDIAN, "raw-big-endian", "Raw big endian", "Samples of the .raw volume are big endian",
        PropKind::Boolean, kReady, kFrame}
        .boolean(false)
        .at(FIELD(bool, raw.big_endian)),
    Row{PROP_RAW_SKIP, "raw-skip", "Raw header skip", "Header to skip before the .raw samples (bytes)",
        PropKind::UInt64, kReady, kFrame}
        .ints(0, G_MAXUINT64, 0)
        .at(FIELD(guint64, raw.header_skip)),
    Row{PROP_RAW_SPACING, "raw-spacing", "Raw spacing",
        "Voxel spacing <x, y, z> of the .raw volume, default <1, 1, 1> (x,y,z parses too)", PropKind::Array, kReady,
        kFrame}
        .doubles(0.0, G_MAXFLOAT, 1.0)
        .convert(set_raw_spacing, get_raw_spacing),
    Row{PROP_TIMESTEP, "timestep", "Time step", "Time step of a series location (%d); clamped", PropKind::Int, kLive,
        kFrame}
        .ints(0, G_MAXINT, DEFAULT_TIMESTEP)
        .at(FIELD(int, timestep)),
    Row{PROP_WINDOW_MIN, "window-min", "Window minimum",
        "Value mapped to the start of the transfer function (window-min >= window-max: automatic)", PropKind::Double,
        kLive, kFrame}
        .doubles(-G_MAXDOUBLE, G_MAXDOUBLE, DEFAULT_WINDOW)
        .at(FIELD(double, window_min)),
    Row{PROP_WINDOW_MAX, "window-max", "Window maximum",
        "Value mapped to the end of the transfer function (window-min >= window-max: automatic)", PropKind::Double,
        kLive, kFrame}
        .doubles(-G_MAXDOUBLE, G_MAXDOUBLE, DEFAULT_WINDOW)
        .at(FIELD(double, window_max)),
    Row{PROP_TRANSFER_FUNCTION, "transfer-function", "Transfer function",
        "A preset name (grayscale, bone, fire, cool-warm, supernova, iso, interface, ct-soft), a control point file, "
        "or auto (chosen by dataset)",
        PropKind::String, kLive, kFrame}
        .string(DEFAULT_TRANSFER_FUNCTION)
        .at(FIELD(std::string, transfer_function)),
    Row{PROP_SHADING, "shading", "Shading", "Local lighting from on-the-fly gradients (off: no gradient is fetched)",
        PropKind::Boolean, kLive, kFrame}
        .boolean(DEFAULT_SHADING)
        .at(FIELD(bool, features.shading)),
    Row{PROP_JITTER, "jitter", "Jitter", "Deterministic per-pixel ray start offset", PropKind::Boolean, kLive, kFrame}
        .boolean(DEFAULT_JITTER)
        .at(FIELD(bool, features.jitter)),
    Row{PROP_CLIP_BOX, "clip-box", "Clip box",
        "<x0, y0, z0, x1, y1, z1> in [0,1] of the volume box (x0,y0,z0,x1,y1,z1 parses too); empty (<>, the default): "
        "no clipping",
        PropKind::Array, kLive, kFrame}
        .doubles(-G_MAXFLOAT, G_MAXFLOAT, 0.0)
        .convert(set_clip_box, get_clip_box),
    Row{PROP_STEP, "step", "Step", "Reference (level 7) ray step in voxel lengths", PropKind::Double, kLive, kFrame}
        .doubles(0.05, 8.0, DEFAULT_STEP)
        .at(FIELD(double, step)),
    Row{PROP_CAMERA_PATH, "camera-path", "Camera path",
        "Key frame file (t azimuth elevation distance [fov]) driving the camera", PropKind::String, kReady, kFrame}
        .string(nullptr)
        .at(FIELD(std::string, camera_path)),
    Row{PROP_FRAME_TIME, "frame-time", "Frame time",
        "Render budget (ms) per frame when refining on its own; 0: always refine to level 7", PropKind::UInt, kLive,
        kNoFrame}
        .ints(0, 60000, DEFAULT_FRAME_TIME)
        .at(FIELD(guint, frame_time_ms)),
    Row{PROP_PLAN_TIMEOUT, "plan-timeout", "Plan timeout",
        "How long (ms) to wait for a steering plan before refining on its own", PropKind::UInt, kLive, kNoFrame}
        .ints(1, 60000, DEFAULT_PLAN_TIMEOUT)
        .at(FIELD(guint, plan_timeout_ms)),
    Row{PROP_EGL_DEVICE, "egl-device", "EGL device",
        "Index of the EGL device to render on (-1: a GPU if present, else Mesa surfaceless)", PropKind::Int, kReady,
        kFrame}
        .ints(-1, 64, DEFAULT_EGL_DEVICE)
        .at(FIELD(int, egl_device)),
    Row{PROP_BACKGROUND, "background", "Background", "Background colour 0xRRGGBB", PropKind::UInt, kLive, kFrame}
        .ints(0, 0xffffff, DEFAULT_BACKGROUND)
        .at(FIELD(uint32_t, background)),
    Row{PROP_REQUEST_PORT, "request-port", "Request port",
        "Port on which to receive frame requests from remote clients (volraynav); 0: off", PropKind::UInt, kReady,
        kNoFrame}
        .ints(0, 65535, DEFAULT_REQUEST_PORT)
        .at(FIELD(guint, request_port)),
    Row{PROP_REQUEST_ADDRESS, "request-address", "Request address", "Local address to receive frame requests on",
        PropKind::String, kReady, kNoFrame}
        .string(DEFAULT_REQUEST_ADDRESS)
        .at(FIELD(std::string, request_address)),
    Row{PROP_REQUEST_PROTOCOL, "request-protocol", "Request protocol", "Transport of the frame requests",
        PropKind::Enum, kReady, kNoFrame}
        .enumerated(volray_request_protocol_get_type, DEFAULT_REQUEST_PROTOCOL)
        .at(FIELD(int, request_protocol)),
};
const size_t kVolraySrcRowCount = G_N_ELEMENTS(kVolraySrcRows);

}  // namespace balance
