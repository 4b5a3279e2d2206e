// The two child processes of the netns link (run_netns.cpp starts them: the
// bench execs itself with the hidden option --role server|client).
//
// Protocol.  The server child tags every frame it sends: a custom downstream
// event "eval-frame" (request id, render s, the monotonic time the frame left the
// encoder, bytes) goes in front of the frame into rtpgstpay, which carries
// serialized custom events in band; the client catches it behind rtpgstdepay and
// keys it by the next buffer's timestamp.  So the client knows, for every
// encoder, which request a decoded frame answers.  Requests go the other way as
// frame requests (volraynav -> volraysrc request-port, UDP).  Both children
// print lines on stdout: the server "quality REQUEST Q ALPHA BUDGET ITERATIONS
// REASON" (balanceenc's message, posted after the push, so not in the tag); the
// client "ready", then per shown frame "frame K REQUEST LATENCY RENDER TRANSFER
// BYTES" with the image in FRAMES/K.rgba, "lost PACKETS" and "done" (or "error
// TEXT").  Times are steady_clock (CLOCK_MONOTONIC), the same in both namespaces.
#pragma once

#include <string>

namespace balance::eval {

// Runs the server pipeline `desc` until stdin closes (the bench is done with
// this configuration, or died).  Returns the exit status.
int server_role(const std::string &desc, double T);

// Runs the client pipeline `desc` and plays the user (play_user.h) for `poses`
// requests, writing the shown frames to `frames_dir`.  Returns the exit status.
int client_role(const std::string &desc, double T, int poses, const std::string &frames_dir);

}  // namespace balance::eval
