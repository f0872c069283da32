#pragma once
// Fast text output for the exporters (internal): shortest round-trip numbers (std::to_chars),
// JSON string escaping, base64. Appends to a caller-owned string so buffers are reused.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace pingpose::session {

// Shortest text that reads back to the same double; "null" / empty for non-finite values
// depending on the caller (json: null, csv: empty cell).
void appendNumber(std::string& out, double v);
void appendUint(std::string& out, std::uint64_t v);
// A JSON string literal with quotes; invalid UTF-8 bytes become U+FFFD.
void appendJsonString(std::string& out, std::string_view s);
// A CSV cell: quoted (with doubled quotes) when it contains a comma, quote or line break.
void appendCsvText(std::string& out, std::string_view s);
void appendBase64(std::string& out, std::span<const std::uint8_t> bytes);

// Minimal JSON object writer on top of the functions above.
class JsonObject {
 public:
  explicit JsonObject(std::string& out) : out_(out) { out_ += '{'; }
  JsonObject& key(std::string_view k) {
    if (!first_) out_ += ',';
    first_ = false;
    out_ += '"';
    out_ += k;
    out_ += "\":";
    return *this;
  }
  JsonObject& num(std::string_view k, double v);
  JsonObject& uint(std::string_view k, std::uint64_t v) {
    key(k);
    appendUint(out_, v);
    return *this;
  }
  JsonObject& boolean(std::string_view k, bool v) {
    key(k);
    out_ += v ? "true" : "false";
    return *this;
  }
  JsonObject& str(std::string_view k, std::string_view v) {
    key(k);
    appendJsonString(out_, v);
    return *this;
  }
  // Starts a nested object under k; close it with end().
  JsonObject& begin(std::string_view k) {
    key(k);
    out_ += '{';
    first_ = true;
    return *this;
  }
  JsonObject& end() {
    out_ += '}';
    first_ = false;
    return *this;
  }
  void close() { out_ += '}'; }

 private:
  std::string& out_;
  bool first_ = true;
};

}  // namespace pingpose::session
