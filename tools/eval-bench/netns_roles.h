// SPDX-License-Identifier: LGPL-2.1-or-later
// The two child processes of the netns link (run_netns.cpp starts them: the
// bench execs itself as `eval-bench --netns-role server|client ...`, an
// internal command line of its own that eval-bench's options and --help do
// not show).
//
// Protocol.  Every frame the server sends has a key that the client can read
// too: with rtpgstpay (x264, JPEG, and balanceenc without feedback) the server
// puts a custom downstream event "eval-frame" (the request id) in front of the
// frame into rtpgstpay, which carries serialized custom events in band, and the
// client catches it behind rtpgstdepay and keys it by the next buffer's
// timestamp; with rtpbalancepay (balanceenc with feedback) the key is the frame
// number of the balance frame header (codec/frame_header.h), read on both
// sides.  Requests go the other way as frame requests (volraynav -> volraysrc
// request-port, UDP).  Both children print lines on stdout.  The server: "sent
// KEY REQUEST RENDER SENT BYTES" per frame into the payloader (SENT the
// monotonic time it left the encoder) and "quality REQUEST Q ALPHA BUDGET
// ITERATIONS REASON BANDWIDTH SOURCE TWCC" (balanceenc's message, posted after
// the push).  The client: "ready", then per shown frame "frame K KEY LATENCY
// REQUESTED ARRIVED" (REQUESTED when the user asked, ARRIVED when the frame left
// the depayloader) with the image in FRAMES/K.rgba, "lost PACKETS" and "done"
// (or "error TEXT"); with steps, "step K" before request K, and it waits for a
// line on its stdin (the bench has changed the link's rate).  The bench joins
// the two by key.  Times are steady_clock (CLOCK_MONOTONIC), the same in both
// namespaces.
//
// With an RTP session (an rtpbin named rb, the feedback pipelines of
// pipelines.h) both children set its RTCP interval (rtcp_interval_s) and the
// server sets balanceenc's `rtpbin` property to it.
#pragma once

#include <string>

namespace balance::eval {

// The minimum RTCP interval of both ends' session for a latency target T: a
// quarter of T, so that the receiver's transport-wide feedback comes about once
// per frame (a frame takes at least T) instead of rtpbin's batches every 0.5 s.
double rtcp_interval_s(double T);

// Runs the server pipeline `desc` until stdin closes (the bench is done with
// this configuration, or died).  Returns the exit status.
int server_role(const std::string &desc, double T);

// Runs the client pipeline `desc` and plays the user (play_user.h) for `poses`
// requests, writing the shown frames to `frames_dir`; with step_requests > 0
// it hands over to the bench before every step_requests-th request.  Returns
// the exit status.
int client_role(const std::string &desc, double T, int poses, int warm_up, const std::string &frames_dir,
                int step_requests);

// The children's command line: argv[1] is kNetnsRoleOption, then ROLE and
// --pipeline DESC --T SECONDS, and for the client --poses N --warm-up N
// --frames DIR --step-requests N.  Returns the exit status (2: bad arguments).
constexpr const char *kNetnsRoleOption = "--netns-role";
int netns_role_main(int argc, char **argv);

}  // namespace balance::eval
