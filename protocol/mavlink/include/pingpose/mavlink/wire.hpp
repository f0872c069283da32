#pragma once
// The machinery behind the messages' field lists (messages.hpp): the X.25 CRC, MAVLink's wire
// types and the visitors that lay a message out, compute its CRC_EXTRA and copy it to and from
// a payload. Everything here is constexpr or inline; nothing allocates.
#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <type_traits>

namespace pingpose::mavlink {

inline constexpr std::size_t kMaxPayloadBytes = 255;

// --- X.25 CRC (CRC-16/MCRF4XX): initial 0xFFFF, reflected polynomial 0x1021, no final xor ---
inline constexpr std::uint16_t kCrcInit = 0xFFFF;

constexpr std::uint16_t crcAccumulate(std::uint8_t byte, std::uint16_t crc) {
  std::uint8_t tmp = static_cast<std::uint8_t>(byte ^ (crc & 0xFF));
  tmp = static_cast<std::uint8_t>(tmp ^ (tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}
constexpr std::uint16_t crcAccumulate(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (const std::uint8_t b : bytes) crc = crcAccumulate(b, crc);
  return crc;
}
constexpr std::uint16_t crcAccumulate(std::string_view text, std::uint16_t crc) {
  for (const char c : text) crc = crcAccumulate(static_cast<std::uint8_t>(c), crc);
  return crc;
}

namespace detail {
// kCrcTables[k][b]: the CRC (from 0) of byte b followed by k zero bytes, for slicing by 8.
consteval std::array<std::array<std::uint16_t, 256>, 8> crcTables() {
  std::array<std::array<std::uint16_t, 256>, 8> t{};
  for (int b = 0; b < 256; ++b) t[0][b] = crcAccumulate(static_cast<std::uint8_t>(b), 0);
  for (int k = 1; k < 8; ++k)
    for (int b = 0; b < 256; ++b)
      t[k][b] = static_cast<std::uint16_t>((t[k - 1][b] >> 8) ^ t[0][t[k - 1][b] & 0xFF]);
  return t;
}
inline constexpr auto kCrcTables = crcTables();
}  // namespace detail

// crcAccumulate(bytes, crc), 8 bytes per step (the frames' CRC).
inline std::uint16_t crcAccumulateFast(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  const auto& t = detail::kCrcTables;
  const std::uint8_t* p = bytes.data();
  std::size_t n = bytes.size();
  for (; n >= 8; n -= 8, p += 8) {
    const auto x = static_cast<std::uint16_t>(crc ^ (p[0] | (p[1] << 8)));
    crc = static_cast<std::uint16_t>(t[7][x & 0xFF] ^ t[6][x >> 8] ^ t[5][p[2]] ^ t[4][p[3]] ^
                                     t[3][p[4]] ^ t[2][p[5]] ^ t[1][p[6]] ^ t[0][p[7]]);
  }
  for (; n > 0; --n, ++p) crc = static_cast<std::uint16_t>((crc >> 8) ^ t[0][(crc ^ *p) & 0xFF]);
  return crc;
}

// --- Wire types: the C types of MAVLink's XML, one byte order (little-endian) ---
template <class T>
struct WireType;
#define PINGPOSE_MAVLINK_WIRE_TYPE(T, NAME)         \
  template <>                                       \
  struct WireType<T> {                              \
    static constexpr std::string_view kName = NAME; \
    static constexpr std::size_t kSize = sizeof(T); \
  };
PINGPOSE_MAVLINK_WIRE_TYPE(char, "char")
PINGPOSE_MAVLINK_WIRE_TYPE(std::int8_t, "int8_t")
PINGPOSE_MAVLINK_WIRE_TYPE(std::uint8_t, "uint8_t")
PINGPOSE_MAVLINK_WIRE_TYPE(std::int16_t, "int16_t")
PINGPOSE_MAVLINK_WIRE_TYPE(std::uint16_t, "uint16_t")
PINGPOSE_MAVLINK_WIRE_TYPE(std::int32_t, "int32_t")
PINGPOSE_MAVLINK_WIRE_TYPE(std::uint32_t, "uint32_t")
PINGPOSE_MAVLINK_WIRE_TYPE(std::int64_t, "int64_t")
PINGPOSE_MAVLINK_WIRE_TYPE(std::uint64_t, "uint64_t")
PINGPOSE_MAVLINK_WIRE_TYPE(float, "float")
PINGPOSE_MAVLINK_WIRE_TYPE(double, "double")
#undef PINGPOSE_MAVLINK_WIRE_TYPE

// A field's member type: a wire type or a std::array of one (a MAVLink array field).
template <class T>
struct FieldShape {
  using Element = T;
  static constexpr std::size_t kCount = 0;  // not an array
};
template <class T, std::size_t N>
struct FieldShape<std::array<T, N>> {
  using Element = T;
  static constexpr std::size_t kCount = N;
};
template <class T>
inline constexpr std::size_t kFieldBytes = WireType<typename FieldShape<T>::Element>::kSize*(
    FieldShape<T>::kCount == 0 ? 1 : FieldShape<T>::kCount);

template <class T>
using UnsignedOf = std::conditional_t<
    sizeof(T) == 1, std::uint8_t,
    std::conditional_t<sizeof(T) == 2, std::uint16_t,
                       std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;

// --- Visitors. A message's visitFields(v, m) calls, in wire order,
//   v.base(name, member)       for each base field (size-sorted, as MAVLink lays them out)
//   v.extension(name, member)  for each extension field, in XML order, after all base fields

// Lays a message out and computes its CRC_EXTRA per the MAVLink spec: the CRC of
// "NAME " then, for each base field, "type name " and, for an array, its length as one byte;
// CRC_EXTRA = low byte ^ high byte.
struct LayoutVisitor {
  std::uint16_t crc = kCrcInit;
  std::size_t base_length = 0;
  std::size_t length = 0;
  std::size_t last_base_size = 8;
  bool sorted = true;  // base fields by non-increasing element size, extensions after them
  bool in_extensions = false;

  template <class T>
  constexpr void base(const char* name, const T&) {
    using Shape = FieldShape<T>;
    using Wire = WireType<typename Shape::Element>;
    if (in_extensions || Wire::kSize > last_base_size) sorted = false;
    last_base_size = Wire::kSize;
    crc = crcAccumulate(Wire::kName, crc);
    crc = crcAccumulate(' ', crc);
    crc = crcAccumulate(std::string_view(name), crc);
    crc = crcAccumulate(' ', crc);
    if constexpr (Shape::kCount != 0) crc = crcAccumulate(std::uint8_t{Shape::kCount}, crc);
    base_length += kFieldBytes<T>;
    length += kFieldBytes<T>;
  }
  template <class T>
  constexpr void extension(const char*, const T&) {
    in_extensions = true;
    length += kFieldBytes<T>;
  }
};

struct MessageLayout {
  std::uint8_t crc_extra = 0;
  std::size_t min_length = 0;  // base fields only (the MAVLink 1 length)
  std::size_t length = 0;      // with the extension fields
  bool sorted = false;
};

template <class Msg>
consteval MessageLayout layoutOf() {
  LayoutVisitor v;
  v.crc = crcAccumulate(std::string_view(Msg::kName), v.crc);
  v.crc = crcAccumulate(' ', v.crc);
  const Msg m{};
  Msg::visitFields(v, m);
  return {static_cast<std::uint8_t>((v.crc & 0xFF) ^ (v.crc >> 8)), v.base_length, v.length,
          v.sorted};
}
template <class Msg>
inline constexpr MessageLayout kLayout = layoutOf<Msg>();

// The self-check each message is declared with: its field list reproduces the spec's
// CRC_EXTRA and lengths and is in wire order.
template <class Msg>
consteval bool layoutMatches(std::size_t spec_min_length, std::size_t spec_length) {
  constexpr MessageLayout l = kLayout<Msg>;
  return l.crc_extra == Msg::kCrcExtra && l.min_length == spec_min_length &&
         l.length == spec_length && l.sorted && l.length <= kMaxPayloadBytes;
}

// Writes every field at its wire offset; the caller provides kLayout<Msg>.length bytes.
struct PayloadWriter {
  std::uint8_t* out;
  std::size_t pos = 0;

  template <class T>
  void base(const char*, const T& v) {
    put(v);
  }
  template <class T>
  void extension(const char*, const T& v) {
    put(v);
  }

 private:
  template <class T>
  void put(const T& v) {
    if constexpr (FieldShape<T>::kCount != 0) {
      for (const auto& e : v) put(e);
    } else if constexpr (std::endian::native == std::endian::little) {
      std::memcpy(out + pos, &v, sizeof(T));
      pos += sizeof(T);
    } else {
      const auto u = std::bit_cast<UnsignedOf<T>>(v);
      for (std::size_t i = 0; i < sizeof(T); ++i)
        out[pos + i] = static_cast<std::uint8_t>(u >> (8 * i));
      pos += sizeof(T);
    }
  }
};

// Reads every field from its wire offset; bytes past the end of in read as zero (MAVLink 2's
// truncated payloads).
struct PayloadReader {
  std::span<const std::uint8_t> in;
  std::size_t pos = 0;

  template <class T>
  void base(const char*, T& v) {
    get(v);
  }
  template <class T>
  void extension(const char*, T& v) {
    get(v);
  }

 private:
  template <class T>
  void get(T& v) {
    if constexpr (FieldShape<T>::kCount != 0) {
      for (auto& e : v) get(e);
    } else if (std::endian::native == std::endian::little && pos + sizeof(T) <= in.size()) {
      std::memcpy(&v, in.data() + pos, sizeof(T));
      pos += sizeof(T);
    } else {
      using U = UnsignedOf<T>;
      U u = 0;
      const std::size_t n = pos >= in.size() ? 0 : std::min(sizeof(T), in.size() - pos);
      for (std::size_t i = 0; i < n; ++i) u = static_cast<U>(u | (U{in[pos + i]} << (8 * i)));
      v = std::bit_cast<T>(u);
      pos += sizeof(T);
    }
  }
};

// Writes m's full payload (extensions included) into out; returns its length.
template <class Msg>
std::size_t encodePayload(const Msg& m, std::span<std::uint8_t, kMaxPayloadBytes> out) {
  PayloadWriter w{out.data()};
  Msg::visitFields(w, m);
  return w.pos;
}

// The message from a payload (shorter ones zero-extended, longer ones' extra bytes ignored).
template <class Msg>
Msg decodePayload(std::span<const std::uint8_t> payload) {
  Msg m{};
  PayloadReader r{payload};
  Msg::visitFields(r, m);
  return m;
}

}  // namespace pingpose::mavlink
