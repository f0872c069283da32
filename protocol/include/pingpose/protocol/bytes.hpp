#pragma once
// Little-endian bytes, the one reader/writer family of the codec and the session files.
// ByteWriter and ByteReader never touch memory outside their span: a write that does not fit
// or a read past the end writes nothing / returns 0 and clears ok() for good, so a caller
// checks once at the end.
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <vector>

namespace pingpose::protocol {

// n <= 8 bytes at p; the caller owns them.
inline void putLe(std::uint8_t* p, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint64_t getLe(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

// Writes into a fixed span.
class ByteWriter {
 public:
  explicit ByteWriter(std::span<std::uint8_t> out) : out_(out) {}
  void u8(std::uint8_t v) { put(v, 1); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u48(std::uint64_t v) { put(v & 0xFFFFFFFFFFFFull, 6); }
  void u64(std::uint64_t v) { put(v, 8); }
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void f32(double v) { u32(std::bit_cast<std::uint32_t>(static_cast<float>(v))); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void bytes(std::span<const std::uint8_t> b) {
    if (!reserve(b.size())) return;
    if (!b.empty()) std::memcpy(out_.data() + pos_, b.data(), b.size());
    pos_ += b.size();
  }
  // Overwrites one byte already written (a flags byte completed later); false if not written.
  bool patchU8(std::size_t at, std::uint8_t v) {
    if (at >= pos_) return false;
    out_[at] = v;
    return true;
  }
  std::size_t size() const { return pos_; }
  std::size_t remaining() const { return out_.size() - pos_; }
  bool ok() const { return ok_; }

 private:
  bool reserve(std::size_t n) {
    if (!ok_ || n > out_.size() - pos_) ok_ = false;
    return ok_;
  }
  void put(std::uint64_t v, int n) {
    if (!reserve(static_cast<std::size_t>(n))) return;
    putLe(out_.data() + pos_, v, n);
    pos_ += static_cast<std::size_t>(n);
  }
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(get(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(get(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(get(4)); }
  std::uint64_t u48() { return get(6); }
  std::uint64_t u64() { return get(8); }
  std::int16_t i16() { return static_cast<std::int16_t>(u16()); }
  double f32() { return static_cast<double>(std::bit_cast<float>(u32())); }
  double f64() { return std::bit_cast<double>(u64()); }
  // The next n bytes (empty and !ok() if fewer remain).
  std::span<const std::uint8_t> bytes(std::size_t n) {
    if (!ok_ || n > in_.size() - pos_) {
      ok_ = false;
      return {};
    }
    auto s = in_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  // Everything not read yet.
  std::span<const std::uint8_t> rest() { return bytes(remaining()); }
  std::size_t remaining() const { return in_.size() - pos_; }
  bool ok() const { return ok_; }

 private:
  std::uint64_t get(int n) {
    if (!ok_ || static_cast<std::size_t>(n) > in_.size() - pos_) {
      ok_ = false;
      return 0;
    }
    const std::uint64_t v = getLe(in_.data() + pos_, n);
    pos_ += static_cast<std::size_t>(n);
    return v;
  }
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// Growable output (the exporters; not the recorder's allocation-free path).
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
  // Overwrite bytes already appended (a record length known at its end); at + n <= size().
  void patchU64(std::size_t at, std::uint64_t v) { patch(at, v, 8); }
  void patchU32(std::size_t at, std::uint32_t v) { patch(at, v, 4); }
  std::size_t size() const { return data.size(); }

 private:
  void patch(std::size_t at, std::uint64_t v, int n) {
    if (at <= data.size() && static_cast<std::size_t>(n) <= data.size() - at)
      putLe(data.data() + at, v, n);
  }
};

}  // namespace pingpose::protocol
