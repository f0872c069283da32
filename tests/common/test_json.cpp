#include <gtest/gtest.h>

#include <cmath>

#include "pingpose/common/json.hpp"

namespace pingpose {
namespace {

TEST(Json, WritesNestedStructures) {
  JsonWriter w;
  w.beginObject().key("a").value(1).key("b").beginArray().value(0.5).value(true).endArray();
  w.key("s").value("x\"y\n").key("n").value(std::nan("")).endObject();
  EXPECT_EQ(w.str(), R"({"a":1,"b":[0.5,true],"s":"x\"y\n","n":null})");
}

TEST(Json, EscapesControlCharacters) {
  EXPECT_EQ(JsonWriter::escape(std::string("\x01z", 2)), "\\u0001z");
}

}  // namespace
}  // namespace pingpose

namespace pingpose {
namespace {

TEST(Json, InvalidUtf8BecomesReplacementCharactersAndValidUtf8IsKept) {
  // "é" (2 bytes) kept; a lone continuation byte, an overlong 0xC0 0xAF and a truncated
  // 3-byte sequence at the end are each written byte by byte as U+FFFD.
  const std::string s = "\xc3\xa9|\x80|\xc0\xaf|\xe2\x82";
  EXPECT_EQ(JsonWriter::escape(s), "\xc3\xa9|\\ufffd|\\ufffd\\ufffd|\\ufffd\\ufffd");
}

TEST(Json, NumberFormatsAreTenDigitsOrShortestRoundTrip) {
  JsonWriter ten;
  ten.beginArray().value(0.1 + 0.2).value(1.0 / 3.0).endArray();
  EXPECT_EQ(ten.str(), "[0.3,0.3333333333]");
  std::string out = "x=";  // appends to the caller's string
  JsonWriter shortest(out, JsonNumbers::kShortest);
  shortest.beginArray().value(0.1 + 0.2).value(1e300 * 1e300).value(2.0).endArray();
  EXPECT_EQ(out, "x=[0.30000000000000004,null,2]");
  EXPECT_EQ(&shortest.str(), &out);
}

TEST(Json, ACopyOfAWriterOwnsItsText) {
  JsonWriter a;
  a.beginObject().key("k");
  JsonWriter b = a;
  b.value(1).endObject();
  a.value(2).endObject();
  EXPECT_EQ(a.str(), R"({"k":2})");
  EXPECT_EQ(b.str(), R"({"k":1})");
}

}  // namespace
}  // namespace pingpose
