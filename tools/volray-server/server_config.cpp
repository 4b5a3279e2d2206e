// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's configuration (server_config.h).
#include "tools/volray-server/server_config.h"

#include <gst/gst.h>

#include <algorithm>
#include <cctype>
#include <sstream>

#include "render/io/datasets.h"
#include "render/io/volume.h"
#include "tools/common/cli.h"
#include "tools/common/tool_options.h"

namespace balance {

namespace {

bool valid_name(const std::string &n) {
  if (n.empty() || n.size() > 64) return false;
  return std::all_of(n.begin(), n.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
}

}  // namespace

std::vector<std::pair<std::string, std::string>> parse_users(const std::string &text, const std::string &file) {
  std::vector<std::pair<std::string, std::string>> users;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const size_t colon = line.find(':');
    const std::string where = file + ":" + std::to_string(n) + ": ";
    if (colon == std::string::npos) throw ServerError(where + "expected \"user:password\"");
    const std::string user = trim(line.substr(0, colon));
    const std::string pass = line.substr(colon + 1);
    if (user.empty() || user.find_first_of(" \t") != std::string::npos)
      throw ServerError(where + "empty user name or one with blanks");
    if (pass.empty()) throw ServerError(where + "empty password for user \"" + user + "\"");
    for (const auto &u : users)
      if (u.first == user) throw ServerError(where + "user \"" + user + "\" appears twice");
    users.emplace_back(user, pass);
  }
  if (users.empty()) throw ServerError(file + ": no users (lines \"user:password\")");
  return users;
}

ServerMount parse_mount(const std::string &arg) {
  ServerMount m;
  const size_t eq = arg.find('=');
  if (eq == std::string::npos) {
    m.name = arg;
    m.dataset = arg;
  } else {
    m.name = arg.substr(0, eq);
    const std::string what = arg.substr(eq + 1);
    if (what.rfind("dataset:", 0) == 0)
      m.dataset = what.substr(8);
    else
      m.location = what;
    if (what.empty()) throw ServerError("\"" + arg + "\": nothing after '='");
  }
  if (!valid_name(m.name))
    throw ServerError("\"" + arg + "\": the mount name must be letters, digits, '-', '_' or '.'");
  if (m.location.empty() && m.dataset.empty()) throw ServerError("\"" + arg + "\": no volume");
  return m;
}

void check_config(const ServerConfig &c) {
  if (c.mounts.empty()) throw ServerError("nothing to serve (no volumes)");
  for (size_t i = 0; i < c.mounts.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (c.mounts[i].name == c.mounts[j].name) throw ServerError("mount /" + c.mounts[i].name + " given twice");
  if (c.width < 8 || c.height < 8 || c.fps < 1 || c.latency_ms < 1 || c.max_sessions < 1 || c.port < 0 ||
      c.port > 65535 || c.http_port < -1 || c.http_port > 65535)
    throw ServerError("bad frame size, rate, latency, session limit or port");
  if (c.cert_file.empty() != c.key_file.empty())
    throw ServerError("TLS needs both a certificate (--cert) and its key (--key)");
  for (const ServerMount &m : c.mounts) check_mount_volume(m);
}

void check_mount_volume(const ServerMount &m) {
  const std::string where = "mount /" + m.name + ": ";
  if (m.location.empty()) {
    const auto names = dataset_names();
    if (std::find(names.begin(), names.end(), m.dataset) != names.end()) return;
    std::string list;
    for (const auto &n : names) list += (list.empty() ? "" : ", ") + n;
    throw ServerError(where + "no built-in dataset \"" + m.dataset + "\" (" + list + ")");
  }
  std::vector<std::string> files;
  try {
    files = expand_series(m.location);  // the location itself when it is no series
  } catch (const std::exception &e) {
    throw ServerError(where + e.what());
  }
  for (const std::string &f : files)
    if (!g_file_test(f.c_str(), G_FILE_TEST_IS_REGULAR)) throw ServerError(where + "no volume file " + f);
}

std::string read_text_file(const std::string &path) {
  gchar *text = nullptr;
  gsize len = 0;
  GError *err = nullptr;
  if (!g_file_get_contents(path.c_str(), &text, &len, &err)) {
    std::string msg = "cannot read " + path + ": " + err->message;
    g_error_free(err);
    throw ServerError(msg);
  }
  std::string s(text, len);
  g_free(text);
  return s;
}

CommandLine parse_command_line(int &argc, char **&argv) {
  CommandLine cl;
  ServerConfig &config = cl.config;
  gchar *address = nullptr, *users = nullptr, *cert = nullptr, *key = nullptr, *source_opts = nullptr,
        *encoder_opts = nullptr;
  gint port = config.port, width = config.width, height = config.height, fps = config.fps, latency = config.latency_ms,
       quality = config.quality, http_port = config.http_port, max_sessions = config.max_sessions,
       status_s = cl.status_s;
  gdouble bandwidth = config.bandwidth;
  gboolean no_twcc = FALSE;
  gchar **volumes = nullptr;
  const GOptionEntry entries[] = {
      {"address", 'a', 0, G_OPTION_ARG_STRING, &address, "address to listen on (default 0.0.0.0)", "ADDR"},
      {"port", 'p', 0, G_OPTION_ARG_INT, &port, "RTSP port (default 8554; 0: any, printed)", "PORT"},
      {"http", 0, 0, G_OPTION_ARG_INT, &http_port,
       "the browser viewer on this port: http(s)://HOST:PORT/view/NAME (0: any, printed)", "PORT"},
      {"users", 'u', 0, G_OPTION_ARG_FILENAME, &users, "\"user:password\" lines: only they may connect", "FILE"},
      {"cert", 0, 0, G_OPTION_ARG_FILENAME, &cert, "TLS certificate (PEM): rtsps://", "FILE"},
      {"key", 0, 0, G_OPTION_ARG_FILENAME, &key, "its private key (PEM)", "FILE"},
      {"width", 0, 0, G_OPTION_ARG_INT, &width, "frame width (1024)", "W"},
      {"height", 0, 0, G_OPTION_ARG_INT, &height, "frame height (600)", "H"},
      {"fps", 0, 0, G_OPTION_ARG_INT, &fps, "frame rate (30)", "N"},
      {"latency", 0, 0, G_OPTION_ARG_INT, &latency, "balanceenc's target latency in ms (150)", "MS"},
      {"quality", 0, 0, G_OPTION_ARG_INT, &quality, "0: adaptive (default); 1..100 fixed", "Q"},
      {"bandwidth", 0, 0, G_OPTION_ARG_DOUBLE, &bandwidth, "start bandwidth estimate, bytes/s (2e6)", "BPS"},
      {"source-options", 0, 0, G_OPTION_ARG_STRING, &source_opts,
       "more volraysrc properties, e.g. \"transfer-function=bone shading=true\"", "PROPS"},
      {"encoder-options", 0, 0, G_OPTION_ARG_STRING, &encoder_opts,
       "more balanceenc properties, e.g. \"iteration-time=20 latency-feedback=false\"", "PROPS"},
      {"max-sessions", 0, 0, G_OPTION_ARG_INT, &max_sessions, "sessions at once (16); more get 503", "N"},
      {"no-twcc", 0, 0, G_OPTION_ARG_NONE, &no_twcc, "no transport-wide congestion control feedback", nullptr},
      {"status", 0, 0, G_OPTION_ARG_INT, &status_s, "seconds between status lines (10; 0: none)", "S"},
      {G_OPTION_REMAINING, 0, 0, G_OPTION_ARG_STRING_ARRAY, &volumes, nullptr, "NAME=FILE|NAME=dataset:SET|DATASET"},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  // The strings GOption fills in are ours to free, whatever happens below.
  struct Strings {
    std::vector<gchar **> list;
    gchar ***volumes;
    ~Strings() {
      for (gchar **s : list) g_free(*s);
      g_strfreev(*volumes);
    }
  } owned{{&address, &users, &cert, &key, &source_opts, &encoder_opts}, &volumes};
  std::string option_error;
  if (!parse_tool_options(argc, argv, "NAME=FILE... - an RTSP server with a view per client", entries, nullptr,
                          &option_error))
    throw ServerError(option_error);
  if (!volumes || !volumes[0]) throw ServerError("no volume to serve (e.g. head=/data/head.nii.gz or supernova)");
  for (gchar **v = volumes; *v; ++v) config.mounts.push_back(parse_mount(*v));
  if (address) config.address = address;
  config.port = port;
  config.http_port = http_port;
  if (users) config.users_file = users;
  if (cert) config.cert_file = cert;
  if (key) config.key_file = key;
  if (source_opts) config.source_options = source_opts;
  if (encoder_opts) config.encoder_options = encoder_opts;
  config.width = width;
  config.height = height;
  config.fps = fps;
  config.latency_ms = latency;
  config.quality = quality;
  config.bandwidth = bandwidth;
  config.max_sessions = max_sessions;
  config.twcc = !no_twcc;
  cl.status_s = status_s;
  if (quality < 0 || quality > 100 || bandwidth <= 0 || status_s < 0)
    throw ServerError("bad --quality, --bandwidth or --status");
  return cl;
}

}  // namespace balance
