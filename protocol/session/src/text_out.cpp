#include "text_out.hpp"

#include <charconv>
#include <cmath>

namespace pingpose::session {

void appendCsvText(std::string& out, std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

double asTypedFloat(double v) {
  if (!std::isfinite(v)) return v;
  const float f = static_cast<float>(v);
  if (static_cast<double>(f) != v) return v;
  char buf[32];
  const auto written = std::to_chars(buf, buf + sizeof buf, f);
  double typed = v;
  std::from_chars(buf, written.ptr, typed);
  return typed;
}

void appendBase64(std::string& out, std::span<const std::uint8_t> b) {
  static const char* kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const std::size_t start = out.size();
  out.resize(start + (b.size() + 2) / 3 * 4);
  char* p = out.data() + start;
  std::size_t i = 0;
  for (; i + 3 <= b.size(); i += 3) {
    const std::uint32_t v = (b[i] << 16) | (b[i + 1] << 8) | b[i + 2];
    *p++ = kTable[v >> 18];
    *p++ = kTable[(v >> 12) & 63];
    *p++ = kTable[(v >> 6) & 63];
    *p++ = kTable[v & 63];
  }
  if (i < b.size()) {
    const std::uint32_t v = (b[i] << 16) | (i + 1 < b.size() ? b[i + 1] << 8 : 0);
    *p++ = kTable[v >> 18];
    *p++ = kTable[(v >> 12) & 63];
    *p++ = i + 1 < b.size() ? kTable[(v >> 6) & 63] : '=';
    *p++ = '=';
  }
}

}  // namespace pingpose::session
