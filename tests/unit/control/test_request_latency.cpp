// SPDX-License-Identifier: LGPL-2.1-or-later
// RequestLatency (control/request_latency.h): which request a frame answers,
// coalescing of older requests, repeats, other clients, ageing, the report.
#include <gtest/gtest.h>

#include "control/request_latency.h"

using namespace balance;

namespace {

constexpr uint32_t kClient = 0x1234567u;

FrameRequest request(uint32_t sequence, double azimuth = 30.0) {
  FrameRequest r;
  r.client_id = kClient;
  r.sequence = sequence;
  r.flags = kRequestCamera;
  r.azimuth = azimuth;
  return r;
}

uint32_t echo_of(uint32_t sequence, uint32_t client = kClient) { return request_echo(request_tag(client, sequence)); }

}  // namespace

TEST(RequestLatency, FrameAnswersItsRequestWithTheLatency) {
  RequestLatency m;
  m.sent(request(1, 45.0), 1000);
  const auto a = m.frame(echo_of(1), 4500);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->request.sequence, 1u);
  EXPECT_EQ(a->request.azimuth, 45.0);
  EXPECT_EQ(a->latency_us, 3500);
  EXPECT_EQ(a->coalesced, 0u);
  EXPECT_EQ(m.stats().answered, 1u);
  EXPECT_EQ(m.stats().last_us, 3500);
  EXPECT_EQ(m.stats().min_us, 3500);
  EXPECT_EQ(m.stats().max_us, 3500);
}

TEST(RequestLatency, NewerAnswerCoalescesOlderRequests) {
  RequestLatency m;
  for (uint32_t s = 1; s <= 4; ++s) m.sent(request(s), 100 * s);
  const auto a = m.frame(echo_of(3), 1000);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->request.sequence, 3u);
  EXPECT_EQ(a->coalesced, 2u);
  EXPECT_EQ(a->latency_us, 700);
  // The older ones are gone with it; the newer one still waits.
  EXPECT_FALSE(m.frame(echo_of(1), 1100));
  const auto b = m.frame(echo_of(4), 1200);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->coalesced, 0u);
  EXPECT_EQ(m.stats().answered, 2u);
  EXPECT_EQ(m.stats().coalesced, 2u);
  EXPECT_EQ(m.stats().min_us, 700);
  EXPECT_EQ(m.stats().max_us, 800);
  EXPECT_EQ(m.stats().sum_us, 1500);
}

TEST(RequestLatency, RepeatsAndStrangersAnswerNothing) {
  RequestLatency m;
  m.sent(request(1), 0);
  EXPECT_FALSE(m.frame(0, 10));                        // a frame without an echo
  EXPECT_FALSE(m.frame(echo_of(1, kClient + 2), 10));  // another client's request
  ASSERT_TRUE(m.frame(echo_of(1), 20));
  EXPECT_FALSE(m.frame(echo_of(1), 30));  // the same frame shown again
  EXPECT_EQ(m.stats().answered, 1u);
}

// A still view: the frames after the answer refine it under the same echo
// and answer nothing, so the latency and the report stay the first frame's;
// the same view asked for again under a new sequence is answered by the next
// refinement frame, which carries the new echo.
TEST(RequestLatency, RefinementFramesAnswerNothingAResentViewIsAnswered) {
  RequestLatency m;
  m.sent(request(1), 0);
  ASSERT_TRUE(m.frame(echo_of(1), 40));
  for (int64_t t = 70; t < 1000; t += 30) EXPECT_FALSE(m.frame(echo_of(1), t));
  uint32_t seq = 0, latency = 0;
  ASSERT_TRUE(m.report(seq, latency));
  EXPECT_EQ(seq, 1u);
  EXPECT_EQ(latency, 40u);
  m.sent(request(2), 1000);  // the same camera, a new request
  EXPECT_FALSE(m.frame(echo_of(1), 1010));
  const auto a = m.frame(echo_of(2), 1025);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->latency_us, 25);
  EXPECT_FALSE(m.frame(echo_of(2), 1055));
  EXPECT_EQ(m.stats().answered, 2u);
  EXPECT_EQ(m.stats().max_us, 40);
}

TEST(RequestLatency, OldRequestsAreForgotten) {
  RequestLatency m;
  m.sent(request(1), 0);
  EXPECT_FALSE(m.frame(echo_of(1), RequestLatency::kMaxAgeUs + 1));
  EXPECT_EQ(m.stats().answered, 0u);
}

TEST(RequestLatency, KeepsAtMostMaxPending) {
  RequestLatency m;
  for (uint32_t s = 1; s <= RequestLatency::kMaxPending + 5; ++s) m.sent(request(s), 0);
  EXPECT_FALSE(m.frame(echo_of(5), 1));  // dropped for room
  const auto a = m.frame(echo_of(6), 1);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->coalesced, 0u);
}

TEST(RequestLatency, ReportCarriesTheNewestAnswerBounded) {
  RequestLatency m;
  uint32_t seq = 0, lat = 0;
  EXPECT_FALSE(m.report(seq, lat));
  m.sent(request(7), 0);
  ASSERT_TRUE(m.frame(echo_of(7), 2500));
  ASSERT_TRUE(m.report(seq, lat));
  EXPECT_EQ(seq, 7u);
  EXPECT_EQ(lat, 2500u);
  m.reset();
  EXPECT_FALSE(m.report(seq, lat));
  EXPECT_EQ(m.stats().answered, 0u);
}
