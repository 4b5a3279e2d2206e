// SPDX-License-Identifier: LGPL-2.1-or-later
// eval-bench's JSON writer: every string escaped (quotes, backslashes, control
// characters, invalid UTF-8), non-finite numbers as null, commas and nesting
// placed by the writer, misuse rejected.  Documents are checked as text; that
// they parse is checked by the bench test (check_quick.py reads results.json).
#include "tools/common/json_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

using balance::json_number;
using balance::json_quote;
using balance::JsonWriter;

TEST(JsonQuote, PlainTextIsQuoted) {
  EXPECT_EQ(json_quote(""), "\"\"");
  EXPECT_EQ(json_quote("x264@low"), "\"x264@low\"");
}

TEST(JsonQuote, QuotesAndBackslashesAreEscaped) {
  // The message of a missing element, as gst_parse_launch words it.
  EXPECT_EQ(json_quote("no element \"x264enc\""), "\"no element \\\"x264enc\\\"\"");
  EXPECT_EQ(json_quote("C:\\path\\"), "\"C:\\\\path\\\\\"");
}

TEST(JsonQuote, ControlCharactersAreEscaped) {
  EXPECT_EQ(json_quote("a\nb\tc\rd"), "\"a\\nb\\tc\\rd\"");
  EXPECT_EQ(json_quote("\b\f"), "\"\\b\\f\"");
  EXPECT_EQ(json_quote(std::string("\x01\x1f", 2)), "\"\\u0001\\u001f\"");
  EXPECT_EQ(json_quote(std::string("a\0b", 3)), "\"a\\u0000b\"");
  EXPECT_EQ(json_quote("\x7f"), "\"\x7f\"");  // DEL is allowed as it is
}

TEST(JsonQuote, Utf8PassesInvalidBytesAreReplaced) {
  const std::string text = "\xc3\xa9t\xc3\xa9 \xe2\x86\x92 \xf0\x9f\x99\x82";  // 2-, 3- and 4-byte sequences
  EXPECT_EQ(json_quote(text), "\"" + text + "\"");
  EXPECT_EQ(json_quote("a\xff"
                       "b"),
            "\"a\\ufffdb\"");                                          // not a UTF-8 byte
  EXPECT_EQ(json_quote("\x80"), "\"\\ufffd\"");                        // stray continuation byte
  EXPECT_EQ(json_quote("\xc3"), "\"\\ufffd\"");                        // truncated sequence
  EXPECT_EQ(json_quote("\xc0\xaf"), "\"\\ufffd\\ufffd\"");             // overlong '/'
  EXPECT_EQ(json_quote("\xed\xa0\x80"), "\"\\ufffd\\ufffd\\ufffd\"");  // a UTF-16 surrogate
}

TEST(JsonNumber, FiniteAndNonFinite) {
  EXPECT_EQ(json_number(0.5), "0.5");
  EXPECT_EQ(json_number(0.1), "0.1");
  EXPECT_EQ(json_number(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(json_number(2e6), "2000000");
  EXPECT_EQ(json_number(-3.0), "-3");
  EXPECT_EQ(json_number(1e20), "1e+20");  // valid JSON, and shorter than 21 digits
  EXPECT_EQ(json_number(1.5e-7), "1.5e-07");
  EXPECT_EQ(json_number(0.99256, 4), "0.9926");
  EXPECT_EQ(json_number(12.6, 0), "13");
  EXPECT_EQ(json_number(NAN), "null");
  EXPECT_EQ(json_number(NAN, 4), "null");
  EXPECT_EQ(json_number(std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(json_number(-std::numeric_limits<double>::infinity(), 2), "null");
}

TEST(JsonWriter, NestedDocumentOnOneLine) {
  std::ostringstream o;
  JsonWriter w(o, 0);
  w.begin_object().field("name", "jpeg-best@low").field("available", false).field("reason", "tab\there");
  w.field("ms_ssim", NAN, 4).field("shown", 3).field("bytes", static_cast<size_t>(1254));
  w.key("sweep").begin_array().value(0.3, 2).value(std::string("s")).null().begin_object().end_object().end_array();
  w.key("empty").begin_array().end_array();
  w.end_object();
  EXPECT_TRUE(w.complete());
  EXPECT_EQ(o.str(),
            "{\"name\": \"jpeg-best@low\", \"available\": false, \"reason\": \"tab\\there\", \"ms_ssim\": null, "
            "\"shown\": 3, \"bytes\": 1254, \"sweep\": [0.30, \"s\", null, {}], \"empty\": []}\n");
}

TEST(JsonWriter, KeysAreEscapedToo) {
  std::ostringstream o;
  JsonWriter w(o, 0);
  w.begin_object().field("a\"b", 1).end_object();
  EXPECT_EQ(o.str(), "{\"a\\\"b\": 1}\n");
}

TEST(JsonWriter, PrettyToDepthThenOneLine) {
  std::ostringstream o;
  JsonWriter w(o, 2);
  w.begin_object().key("list").begin_array(true).value(1).value(2).end_array();
  w.key("rows").begin_array().begin_object().field("x", 1).key("f").begin_array().value(2).end_array().end_object();
  w.end_array().end_object();
  EXPECT_EQ(o.str(),
            "{\n"
            "  \"list\": [1, 2],\n"
            "  \"rows\": [\n"
            "    {\"x\": 1, \"f\": [2]}\n"
            "  ]\n"
            "}\n");
}

TEST(JsonWriter, MisuseThrows) {
  std::ostringstream o;
  {
    JsonWriter w(o);
    w.begin_object();
    EXPECT_THROW(w.value(1), std::logic_error);  // a value without a key
    EXPECT_THROW(w.end_array(), std::logic_error);
  }
  {
    JsonWriter w(o);
    EXPECT_THROW(w.key("k"), std::logic_error);  // a key outside an object
    w.begin_array().end_array();
    EXPECT_TRUE(w.complete());
    EXPECT_THROW(w.value(2), std::logic_error);  // a second document
  }
  {
    JsonWriter w(o);
    w.begin_object().key("k");
    EXPECT_THROW(w.key("l"), std::logic_error);
    EXPECT_THROW(w.end_object(), std::logic_error);  // a key without a value
    EXPECT_FALSE(w.complete());
  }
}
