// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's configuration: what it serves (mounts), how (frame size,
// encoder start values, more element properties) and to whom (a users file,
// TLS), read from the command line, the users file and the mount arguments.
// No GStreamer types beyond GLib's option parser; everything that can be
// refused is refused here, before a socket is opened.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace balance {

class ServerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ServerMount {
  std::string name;      // rtsp://HOST:PORT/NAME
  std::string location;  // a volume file for volraysrc, or empty
  std::string dataset;   // a built-in dataset when location is empty
};

struct ServerConfig {
  std::string address = "0.0.0.0";
  int port = 8554;  // 0: any free port (see VolrayServer::port())
  std::vector<ServerMount> mounts;
  int width = 1024, height = 600, fps = 30;
  int latency_ms = 150;             // balanceenc latency
  int quality = 0;                  // balanceenc quality (0: adaptive)
  double bandwidth = 2e6;           // balanceenc's start estimate, bytes/s
  int key_int_max = 30;             // a key frame at least this often (a joining client)
  int slice_size = 600;             // balanceenc slice-size
  std::string source_options;       // more volraysrc properties ("shading=true ...")
  std::string encoder_options;      // more balanceenc properties ("iteration-time=20 ...")
  std::string users_file;           // "user:password" lines; empty: no login
  std::string cert_file, key_file;  // PEM; both or none: TLS (rtsps)
  int max_sessions = 16;            // more get 503
  bool twcc = true;                 // transport-wide congestion control feedback
  int http_port = -1;               // the browser viewer (HTTP, HTTPS with the certificate); -1: none, 0: any
};

// "user:password" lines ('#' comments, blank lines); throws ServerError naming
// the line for anything else (no colon, empty name, duplicate user).
std::vector<std::pair<std::string, std::string>> parse_users(const std::string &text, const std::string &file);

// NAME=LOCATION (a file), NAME=dataset:SET, or a bare built-in dataset name
// (mounted under its own name).  Throws ServerError.
ServerMount parse_mount(const std::string &arg);

// Throws ServerError for what no server can be built from: no mounts, a mount
// name twice, a frame size, rate, latency, session limit or port out of range,
// a certificate without its key, a mount that cannot show anything
// (check_mount_volume).
void check_config(const ServerConfig &config);

// A mount's volume is there: its file exists (every file of a %d series), or
// its dataset is one of the built-in ones (render/io/datasets.h).  Otherwise
// every client of it would get 503 with nothing said; throws ServerError
// naming the mount and why.
void check_mount_volume(const ServerMount &mount);

// The whole of a file (the users file); throws ServerError naming it.
std::string read_text_file(const std::string &path);

// volray-server's command line (GOption, with GStreamer's option group, which
// initialises GStreamer).  status_s: seconds between status lines.
struct CommandLine {
  ServerConfig config;
  int status_s = 10;
};
// Throws ServerError for a bad option or argument (exit status 2).
CommandLine parse_command_line(int &argc, char **&argv);

}  // namespace balance
