#pragma once
// A small JSON writer for reports and line-oriented tool output. Non-finite numbers are
// written as null, so the output is always valid JSON.
#include <string>
#include <string_view>

namespace pingpose {

class JsonWriter {
 public:
  JsonWriter& beginObject();
  JsonWriter& endObject();
  JsonWriter& beginArray();
  JsonWriter& endArray();
  JsonWriter& key(std::string_view k);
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

  const std::string& str() const { return out_; }
  void clear() {
    out_.clear();
    need_comma_ = false;
  }

  static std::string escape(std::string_view s);

 private:
  void separator();
  std::string out_;
  bool need_comma_ = false;
};

}  // namespace pingpose
