// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's SET_PARAMETER body parser (tools/volray-server/set_parameter_body.h)
// on its own: what goes to volraysrc, what is named back, the answer.
#include "tools/volray-server/set_parameter_body.h"

#include <glib.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

using balance::kMaxRequestsPerBody;
using balance::kMaxSetParameterBody;
using balance::parse_set_parameter_body;
using balance::set_parameter_status;
using balance::SetParameterBody;

namespace {

SetParameterBody parse(const std::string &body) {
  return parse_set_parameter_body(reinterpret_cast<const uint8_t *>(body.data()), body.size());
}

std::string base64(const std::string &bytes) {
  gchar *b = g_base64_encode(reinterpret_cast<const guchar *>(bytes.data()), bytes.size());
  std::string s(b);
  g_free(b);
  return s;
}

// A 96-byte stand-in for a frame request, every byte value present.
std::string message(char seed) {
  std::string m(96, '\0');
  for (size_t i = 0; i < m.size(); ++i) m[i] = static_cast<char>(seed + 37 * i);
  return m;
}

}  // namespace

TEST(SetParameterBody, OneRequestIsDecoded) {
  const std::string m = message(1);
  const auto b = parse("volray-request: " + base64(m) + "\r\n");
  ASSERT_EQ(b.messages.size(), 1u);
  EXPECT_EQ(b.messages[0], m);
  EXPECT_TRUE(b.not_understood.empty());
  EXPECT_FALSE(b.too_many);
  EXPECT_FALSE(b.oversized);
  EXPECT_EQ(set_parameter_status(b, true), 200);
  EXPECT_EQ(set_parameter_status(b, false), 400);  // volraysrc refused it
}

TEST(SetParameterBody, NamesWithoutCaseBlanksAndBareNewlines) {
  const std::string m1 = message(2), m2 = message(3);
  const auto b = parse("\n  VOLRAY-Request :\t" + base64(m1) + "  \n\n Volray-request:" + base64(m2));
  ASSERT_EQ(b.messages.size(), 2u);
  EXPECT_EQ(b.messages[0], m1);
  EXPECT_EQ(b.messages[1], m2);
  EXPECT_EQ(set_parameter_status(b, true), 200);
}

TEST(SetParameterBody, EmptyBodyAsksNothing) {
  for (const auto &b : {parse(""), parse("\r\n\r\n  \n"), parse_set_parameter_body(nullptr, 0),
                        parse_set_parameter_body(nullptr, 50)}) {
    EXPECT_TRUE(b.messages.empty());
    EXPECT_TRUE(b.not_understood.empty());
    EXPECT_EQ(set_parameter_status(b, true), 200);
  }
}

TEST(SetParameterBody, OtherParametersAreNamedBack) {
  const std::string m = message(4);
  const auto b = parse("speed: 3\r\nvolray-request: " + base64(m) + "\r\nno colon here\r\n");
  // The request still goes over; the answer names the rest.
  ASSERT_EQ(b.messages.size(), 1u);
  EXPECT_EQ(b.messages[0], m);
  EXPECT_EQ(b.not_understood, "speed\r\nno colon here\r\n");
  EXPECT_EQ(set_parameter_status(b, true), 451);
}

TEST(SetParameterBody, NotBase64GoesOverAsText) {
  // volraysrc counts these malformed: the parser does not judge them.
  const auto b = parse("volray-request: not base64!\r\nvolray-request:\r\n");
  ASSERT_EQ(b.messages.size(), 2u);
  EXPECT_EQ(b.messages[0], "not base64!");
  EXPECT_EQ(b.messages[1], "");
  EXPECT_EQ(set_parameter_status(b, false), 400);
}

TEST(SetParameterBody, TruncatedBase64DecodesWhatIsThere) {
  // A request cut short in transit: fewer bytes than a message, for volraysrc
  // to refuse, never more than the text holds.
  const std::string full = base64(message(5));
  const auto b = parse("volray-request: " + full.substr(0, 41));
  ASSERT_EQ(b.messages.size(), 1u);
  EXPECT_LT(b.messages[0].size(), 96u);
  EXPECT_LE(b.messages[0].size(), 41u * 3 / 4);
  EXPECT_EQ(b.messages[0], message(5).substr(0, b.messages[0].size()));
}

TEST(SetParameterBody, BodyEndsAtItsFirstNul) {
  const std::string m = message(6);
  std::string body = "volray-request: " + base64(m) + "\r\n";
  body += std::string(1, '\0') + "speed: 3\r\nvolray-request: " + base64(message(7)) + "\r\n";
  const auto b = parse(body);
  ASSERT_EQ(b.messages.size(), 1u);
  EXPECT_EQ(b.messages[0], m);
  EXPECT_TRUE(b.not_understood.empty());
}

TEST(SetParameterBody, AtMostEightRequests) {
  // Short messages, so that nine fit within the body limit.
  std::string body;
  for (int i = 0; i < kMaxRequestsPerBody; ++i)
    body += "volray-request: " + base64(message('a' + i).substr(0, 30)) + "\r\n";
  const auto eight = parse(body);
  EXPECT_EQ(eight.messages.size(), static_cast<size_t>(kMaxRequestsPerBody));
  EXPECT_FALSE(eight.too_many);
  EXPECT_EQ(set_parameter_status(eight, true), 200);
  // The ninth and all after it are not read, other parameters after it neither.
  const auto nine = parse(body + "volray-request: " + base64(message('z').substr(0, 30)) + "\r\nspeed: 3\r\n");
  ASSERT_FALSE(nine.oversized);
  EXPECT_EQ(nine.messages.size(), static_cast<size_t>(kMaxRequestsPerBody));
  EXPECT_TRUE(nine.too_many);
  EXPECT_TRUE(nine.not_understood.empty());
  EXPECT_EQ(set_parameter_status(nine, true), 400);
}

TEST(SetParameterBody, OversizedBodyIsNotRead) {
  // Exactly the limit is read; one byte more is not, and its first
  // kMaxSetParameterBody bytes go over as one message (counted malformed).
  std::string at_limit = "volray-request: " + base64(message(8)) + "\r\n";
  at_limit += std::string(kMaxSetParameterBody - at_limit.size(), ' ');
  ASSERT_EQ(at_limit.size(), kMaxSetParameterBody);
  const auto ok = parse(at_limit);
  EXPECT_FALSE(ok.oversized);
  EXPECT_EQ(ok.messages.size(), 1u);
  EXPECT_EQ(set_parameter_status(ok, true), 200);

  const std::string huge = at_limit + std::string(1 << 20, 'x');
  const auto b = parse(huge);
  EXPECT_TRUE(b.oversized);
  ASSERT_EQ(b.messages.size(), 1u);
  EXPECT_EQ(b.messages[0], huge.substr(0, kMaxSetParameterBody));
  EXPECT_EQ(set_parameter_status(b, true), 413);
}

TEST(SetParameterBody, BinaryGarbageIsNamedBackNotDecoded) {
  std::string junk;
  for (int i = 1; i < 256; ++i)
    if (i != '\n' && i != ':') junk += static_cast<char>(i);
  const auto b = parse(junk);
  EXPECT_TRUE(b.messages.empty());
  EXPECT_FALSE(b.not_understood.empty());
  EXPECT_EQ(set_parameter_status(b, true), 451);
}
