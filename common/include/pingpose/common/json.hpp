#pragma once
// The one JSON writer: reports, pingpose-ctl's output, the telemetry JSON and the MCAP
// export. One string rule for all of them: '"', '\\' and control characters escaped (\n, \r,
// \t, else \u00XX), valid UTF-8 copied, every byte of an invalid sequence written as U+FFFD,
// so the output is always valid JSON. Non-finite numbers are written as null.
#include <cstdint>
#include <string>
#include <string_view>

namespace pingpose {

// How JsonWriter writes doubles. kTenDigits ("%.10g") is the established text of the
// scenario reports and of pingpose-ctl (PROTOCOL.md 8.3); kShortest is the shortest text
// that reads back to the same double (std::to_chars), for the exports, which keep every bit.
enum class JsonNumbers { kTenDigits, kShortest };

// Shortest round-trip text of v (std::to_chars; "inf"/"nan" for non-finite values).
void appendShortest(std::string& out, double v);
void appendUint(std::string& out, std::uint64_t v);
// s escaped by the rule above, without quotes.
void appendJsonEscaped(std::string& out, std::string_view s);
// s as a JSON string literal, with quotes.
void appendJsonString(std::string& out, std::string_view s);

class JsonWriter {
 public:
  // Writes into its own string (str()).
  explicit JsonWriter(JsonNumbers numbers = JsonNumbers::kTenDigits) : numbers_(numbers) {}
  // Appends to out, which must outlive the writer (buffers reused by the exporters).
  JsonWriter(std::string& out, JsonNumbers numbers) : out_(&out), numbers_(numbers) {}
  JsonWriter(const JsonWriter& o)
      : own_(o.out_ == &o.own_ ? o.own_ : std::string()),
        out_(o.out_ == &o.own_ ? &own_ : o.out_),
        numbers_(o.numbers_),
        need_comma_(o.need_comma_) {}
  JsonWriter& operator=(const JsonWriter&) = delete;

  JsonWriter& beginObject();
  JsonWriter& endObject();
  JsonWriter& beginArray();
  JsonWriter& endArray();
  JsonWriter& key(std::string_view k);
  // A key that needs no escaping by the rule above (printable ASCII without '"' and '\\',
  // e.g. the field names of the message lists), written without the scan; hot exporter path.
  JsonWriter& plainKey(std::string_view k) {
    separator();
    *out_ += '"';
    *out_ += k;
    *out_ += "\":";
    need_comma_ = false;
    return *this;
  }
  JsonWriter& value(double v);
  JsonWriter& value(long long v);
  JsonWriter& value(int v) { return value(static_cast<long long>(v)); }
  JsonWriter& value(unsigned long long v);
  JsonWriter& value(bool v);
  JsonWriter& value(std::string_view s);
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& null();
  // A value already encoded as JSON text.
  JsonWriter& raw(std::string_view json);
  template <class It>
  JsonWriter& numberArray(It begin, It end) {
    beginArray();
    for (; begin != end; ++begin) value(static_cast<double>(*begin));
    return endArray();
  }

  const std::string& str() const { return *out_; }
  // Starts over; a writer on a caller's string clears that string.
  void clear() {
    out_->clear();
    need_comma_ = false;
  }

  static std::string escape(std::string_view s);

 private:
  void separator();
  std::string own_;
  std::string* out_ = &own_;
  JsonNumbers numbers_;
  bool need_comma_ = false;
};

}  // namespace pingpose
