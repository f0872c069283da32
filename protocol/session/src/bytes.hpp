#pragma once
// Little-endian byte helpers (internal). ByteReader never reads past its span: a short read
// returns 0 and sets failed().
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <vector>

namespace pingpose::session {

inline void putLe(std::uint8_t* p, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint64_t getLe(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

// Writes into a fixed span (sizes are known by the caller).
class ByteWriter {
 public:
  explicit ByteWriter(std::span<std::uint8_t> out) : out_(out) {}
  void u8(std::uint8_t v) { put(v, 1); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void f64(double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, 8);
    put(b, 8);
  }
  void bytes(std::span<const std::uint8_t> b) {
    std::memcpy(out_.data() + pos_, b.data(), b.size());
    pos_ += b.size();
  }
  std::size_t size() const { return pos_; }

 private:
  void put(std::uint64_t v, int n) {
    putLe(out_.data() + pos_, v, n);
    pos_ += static_cast<std::size_t>(n);
  }
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(get(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(get(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(get(4)); }
  std::uint64_t u64() { return get(8); }
  double f64() {
    const std::uint64_t b = get(8);
    double v;
    std::memcpy(&v, &b, 8);
    return v;
  }
  std::span<const std::uint8_t> bytes(std::size_t n) {
    if (failed_ || in_.size() - pos_ < n) {
      failed_ = true;
      return {};
    }
    auto s = in_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  std::size_t remaining() const { return in_.size() - pos_; }
  bool failed() const { return failed_; }

 private:
  std::uint64_t get(int n) {
    if (failed_ || in_.size() - pos_ < static_cast<std::size_t>(n)) {
      failed_ = true;
      return 0;
    }
    const std::uint64_t v = getLe(in_.data() + pos_, n);
    pos_ += static_cast<std::size_t>(n);
    return v;
  }
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  bool failed_ = false;
};

// Growable output for the exporters (not used by the recorder's hot path).
class ByteBuffer {
 public:
  std::vector<std::uint8_t> data;
  void u8(std::uint8_t v) { data.push_back(v); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void bytes(std::span<const std::uint8_t> b) { data.insert(data.end(), b.begin(), b.end()); }
  void bytes(std::string_view s) { data.insert(data.end(), s.begin(), s.end()); }
  void put(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) data.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void patchU64(std::size_t at, std::uint64_t v) { putLe(data.data() + at, v, 8); }
  void patchU32(std::size_t at, std::uint32_t v) { putLe(data.data() + at, v, 4); }
  std::size_t size() const { return data.size(); }
};

}  // namespace pingpose::session
