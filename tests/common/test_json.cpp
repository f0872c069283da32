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
