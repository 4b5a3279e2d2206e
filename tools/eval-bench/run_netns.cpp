// SPDX-License-Identifier: LGPL-2.1-or-later
// A configuration over the kernel link: tc tbf at the configuration's bandwidth
// (changed at each step of the steps scenario), the client child started in its
// namespace first (it binds the video port), then the server child; their
// stdout (netns_roles.h's protocol), joined by frame key, gives the shown
// frames, which are scored here against the references (see run_links.h).
#include <glib/gstdio.h>
#include <poll.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "tools/eval-bench/cpu_hogs.h"
#include "tools/eval-bench/netns_link.h"
#include "tools/eval-bench/netns_roles.h"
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

// What the server child said about a sent frame ("sent ..." lines).
struct SentFrame {
  guint64 request = 0;
  double render = NAN, sent = NAN;
  size_t bytes = 0;
};

// The server's lines: "sent ..." by key, "quality ..." by request; "error ..."
// lines appended to `errors`.
void parse_server(const std::string &text, std::map<guint64, SentFrame> &sent, std::map<guint64, EncInfo> &quality,
                  std::string &errors) {
  std::istringstream sl(text);
  for (std::string line; std::getline(sl, line);) {
    guint64 r, key;
    EncInfo e;
    SentFrame f;
    char reason[64] = "", source[32] = "";
    if (std::sscanf(line.c_str(),
                    "quality %" G_GUINT64_FORMAT
                    " %lf %lf %lf %d %63s %lf %31s %llu %lf %lf %lf %lf %lf %lf %lf %lf %lf",
                    &r, &e.quality, &e.alpha, &e.budget, &e.iterations, reason, &e.bandwidth, source, &e.twcc_reports,
                    &e.delivery_margin, &e.released_margin, &e.delivery_miss, &e.elapsed, &e.planned_latency,
                    &e.latency_estimate, &e.error_predicted, &e.error_quantization, &e.rays) == 18) {
      e.reason = reason, e.source = source;
      quality[r] = e;
    } else if (std::sscanf(line.c_str(), "sent %" G_GUINT64_FORMAT " %" G_GUINT64_FORMAT " %lf %lf %zu", &key,
                           &f.request, &f.render, &f.sent, &f.bytes) == 5) {
      sent[key] = f;
    } else if (line.rfind("error", 0) == 0) {
      errors += line + "; ";
    }
  }
}

}  // namespace

void run_netns(const Config &cfg, const Dataset &ds, const RunContext &ctx, RunResult &res) {
  const Scale &sc = *ctx.scale;
  const double T = res.latency_target;
  NetnsLink &link = *ctx.netns;
  res.feedback = ctx.feedback;
  std::string err;
  if (!link.shape(res.bandwidth, err)) {
    res.available = false, res.reason = "tc: " + err;
    return;
  }
  res.rates.push_back({now_s(), res.bandwidth, 0});
  const int poses = cfg.requests() > 0 ? cfg.requests() : sc.poses;
  // The encoders are told the rate the link leaves to their bytes, as
  // balanceshaper's rate is (it counts payload only): a frame that fills a
  // budget computed from tbf's rate arrives ~10 % of its transfer time late
  // (one of nine cpu1024 frames at the low bandwidth, 14 ms after T).
  res.payload_share = netns_payload_share(ctx.feedback);
  const double payload_rate = res.bandwidth * res.payload_share;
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
  // --client-load: the client's CPU busy from before it starts to after it ends.
  const int client_cpu = ctx.client_load > 0 ? client_load_cpu() : -1;
  CpuHogs hogs(client_cpu >= 0 ? ctx.client_load : 0, client_cpu);
  const pid_t cpid =
      link.spawn(false,
                 {ctx.self, kNetnsRoleOption, "client", "--pipeline", netns_client_pipeline(pp, ctx.feedback), "--T",
                  tbuf, "--poses", std::to_string(poses), "--warm-up", std::to_string(sc.warm_up_requests), "--frames",
                  frames_dir, "--step-requests", std::to_string(cfg.steps.empty() ? 0 : cfg.step_requests)},
                 cin, cout, client_cpu);
  std::string ctext, stext;
  pid_t spid = -1;
  if (cpid > 0 && await_line(cout, "ready", now_s() + 20, ctext))
    spid = link.spawn(
        true,
        {ctx.self, kNetnsRoleOption, "server", "--pipeline", netns_server_pipeline(pp, ctx.feedback), "--T", tbuf}, sin,
        sout);
  // The steps scenario: the client stops before the first request of each step
  // ("step K"); the link gets the step's rate, then the client goes on.
  auto on_client_line = [&](const std::string &line) {
    int k = 0;
    if (cfg.steps.empty() || std::sscanf(line.c_str(), "step %d", &k) != 1 || cfg.step_requests <= 0) return;
    const size_t s = static_cast<size_t>(k / cfg.step_requests);
    if (s < cfg.steps.size()) {
      const double rate = ds.bandwidths.at(cfg.steps[s].bw) * cfg.steps[s].factor;
      std::string tc_err;
      if (link.shape(rate, tc_err))
        res.rates.push_back({now_s(), rate, k});
      else
        err += "tc at step " + std::to_string(s) + ": " + tc_err + "; ";
    }
    const char go[] = "go\n";
    if (write(cin, go, sizeof go - 1) < 0) err += "cannot resume the client; ";
  };
  int cst = -1, sst = -1;
  if (cpid > 0) {
    // The client gives up on its own (10 s warm-up, 20 T + 5 s per request); this is the backstop.
    ctext += collect_child(cpid, cout, now_s() + 20 + poses * (20 * T + 6), cst, on_client_line);
    close(cin);
  }
  if (spid > 0) {
    close(sin);  // the server stops when its stdin closes
    stext = collect_child(spid, sout, now_s() + 10, sst);
  }
  std::string errors = err;
  std::map<guint64, SentFrame> sent;
  std::map<guint64, EncInfo> quality;
  parse_server(stext, sent, quality, errors);
  bool done = false;
  std::istringstream cl(ctext);
  for (std::string line; std::getline(cl, line);) {
    int k;
    guint64 key;
    double arrived;
    FrameRecord rec;
    unsigned long long lost;
    if (std::sscanf(line.c_str(), "frame %d %" G_GUINT64_FORMAT " %lf %lf %lf", &k, &key, &rec.latency,
                    &rec.requested_at, &arrived) == 5 &&
        k >= 0 && k < static_cast<int>(ds.refs.size())) {
      // Joined with what the server said about the frame of that key.
      auto f = sent.find(key);
      rec.render = NAN, rec.transfer = NAN;
      if (f != sent.end())
        rec.request = f->second.request, rec.render = f->second.render, rec.transfer = arrived - f->second.sent,
        rec.bytes = f->second.bytes;
      auto q = f != sent.end() ? quality.find(rec.request) : quality.end();
      if (q != quality.end()) rec.enc = q->second, rec.quality = q->second.quality;
      rec.pose = k;
      Image img;
      img.w = sc.width, img.h = sc.height;
      img.rgba.resize(static_cast<size_t>(img.w) * img.h * 4);
      const std::string path = frames_dir + "/" + std::to_string(k) + ".rgba";
      std::ifstream in(path, std::ios::binary);
      if (in.read(reinterpret_cast<char *>(img.rgba.data()), static_cast<std::streamsize>(img.rgba.size()))) {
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
  res.requested = done ? poses : static_cast<int>(res.frames.size());
  if (!done) errors += "client did not finish (status " + std::to_string(cst) + "); ";
  if (cpid <= 0 || spid <= 0) errors += "could not start the client/server in the namespaces; ";
  if (res.frames.empty() || !done) {
    res.available = false;
    res.reason = errors.empty() ? "no frame shown" : errors;
  }
}

}  // namespace balance::eval
