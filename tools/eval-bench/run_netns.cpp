// A configuration over the kernel link: tc tbf at the configuration's bandwidth,
// the client child started in its namespace first (it binds the video port),
// then the server child; their stdout (netns_roles.h's protocol) gives the shown
// frames, which are scored here against the references (see run_links.h).
#include <glib/gstdio.h>
#include <poll.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "tools/eval-bench/netns_link.h"
#include "tools/eval-bench/pipelines.h"
#include "tools/eval-bench/run_links.h"
#include "tools/eval-bench/scoring.h"

namespace balance::eval {
namespace {

// Reads `fd` into `text` until a line equal to `line` arrived; false at `deadline` or EOF.
bool await_line(int fd, const std::string &line, double deadline, std::string &text) {
  char buf[1024];
  while (now_s() < deadline) {
    if (("\n" + text).find("\n" + line + "\n") != std::string::npos) return true;
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) return false;
    text.append(buf, static_cast<size_t>(n));
  }
  return false;
}

// The server's "quality ..." lines by request; "error ..." lines appended to `errors`.
std::map<guint64, EncInfo> parse_server(const std::string &text, std::string &errors) {
  std::map<guint64, EncInfo> quality;
  std::istringstream sl(text);
  for (std::string line; std::getline(sl, line);) {
    guint64 r;
    EncInfo e;
    char reason[64] = "";
    if (std::sscanf(line.c_str(), "quality %" G_GUINT64_FORMAT " %lf %lf %lf %d %63s", &r, &e.quality, &e.alpha,
                    &e.budget, &e.iterations, reason) == 6) {
      e.reason = reason;
      quality[r] = e;
    } else if (line.rfind("error", 0) == 0) {
      errors += line + "; ";
    }
  }
  return quality;
}

}  // namespace

void run_netns(const Config &cfg, const Dataset &ds, const RunContext &ctx, RunResult &res) {
  const Scale &sc = *ctx.scale;
  const double T = res.latency_target;
  NetnsLink &link = *ctx.netns;
  std::string err;
  if (!link.shape(res.bandwidth, err)) {
    res.available = false, res.reason = "tc: " + err;
    return;
  }
  // The encoders are told the rate the link leaves to their bytes, as
  // balanceshaper's rate is (it counts payload only): a frame that fills a
  // budget computed from tbf's rate arrives ~10 % of its transfer time late
  // (one of nine cpu1024 frames at the low bandwidth, 14 ms after T).
  const double payload_rate = res.bandwidth * NetnsLink::kPayloadShare;
  const PipelineParts pp = pipeline_parts(cfg, ds, sc, T, payload_rate, netns_request_properties());
  gchar *dir = g_dir_make_tmp("eval-bench-XXXXXX", nullptr);
  if (!dir) {
    res.available = false, res.reason = "no temporary directory";
    return;
  }
  const std::string frames_dir = dir;
  g_free(dir);
  char tbuf[32];
  std::snprintf(tbuf, sizeof tbuf, "%.9f", T);
  int cin = -1, cout = -1, sin = -1, sout = -1;
  const pid_t cpid = link.spawn(false, {ctx.self, "--role", "client", "--pipeline", netns_client_pipeline(pp), "--T",
                                        tbuf, "--poses", std::to_string(sc.poses), "--frames", frames_dir},
                                cin, cout);
  std::string ctext, stext;
  pid_t spid = -1;
  if (cpid > 0 && await_line(cout, "ready", now_s() + 20, ctext))
    spid = link.spawn(true, {ctx.self, "--role", "server", "--pipeline", netns_server_pipeline(pp), "--T", tbuf},
                      sin, sout);
  int cst = -1, sst = -1;
  if (cpid > 0) {
    // The client gives up on its own (10 s warm-up, 20 T + 5 s per request); this is the backstop.
    ctext += collect_child(cpid, cout, now_s() + 20 + sc.poses * (20 * T + 6), cst);
    close(cin);
  }
  if (spid > 0) {
    close(sin);  // the server stops when its stdin closes
    stext = collect_child(spid, sout, now_s() + 10, sst);
  }
  std::string errors;
  const std::map<guint64, EncInfo> quality = parse_server(stext, errors);
  bool done = false;
  std::istringstream cl(ctext);
  for (std::string line; std::getline(cl, line);) {
    int k;
    FrameRecord rec;
    unsigned long long lost;
    if (std::sscanf(line.c_str(), "frame %d %llu %lf %lf %lf %zu", &k, &rec.request, &rec.latency, &rec.render,
                    &rec.transfer, &rec.bytes) == 6 && k >= 0 && k < static_cast<int>(ds.refs.size())) {
      auto q = quality.find(rec.request);
      if (q != quality.end()) rec.enc = q->second, rec.quality = q->second.quality;
      rec.pose = k;
      Image img;
      img.w = sc.width, img.h = sc.height;
      img.rgba.resize(static_cast<size_t>(img.w) * img.h * 4);
      const std::string path = frames_dir + "/" + std::to_string(k) + ".rgba";
      std::ifstream f(path, std::ios::binary);
      if (f.read(reinterpret_cast<char *>(img.rgba.data()), static_cast<std::streamsize>(img.rgba.size()))) {
        score(rec, img, ds.refs[k]);
        res.frames.push_back(rec);
      }
      std::remove(path.c_str());
    } else if (std::sscanf(line.c_str(), "lost %llu", &lost) == 1) {
      res.lost_packets = lost;
    } else if (line == "done") {
      done = true;
    } else if (line.rfind("error", 0) == 0) {
      errors += line + "; ";
    }
  }
  g_rmdir(frames_dir.c_str());
  res.requested = done ? sc.poses : static_cast<int>(res.frames.size());
  if (!done) errors += "client did not finish (status " + std::to_string(cst) + "); ";
  if (cpid <= 0 || spid <= 0) errors += "could not start the client/server in the namespaces; ";
  if (res.frames.empty() || !done) {
    res.available = false;
    res.reason = errors.empty() ? "no frame shown" : errors;
  }
}

}  // namespace balance::eval
