#pragma once
// Shared fixtures of the MAVLink tests: a fixed key, messages with every field non-zero,
// packets copied out of the parser's callback.
#include <cstdint>
#include <type_traits>
#include <vector>

#include "pingpose/mavlink/codec.hpp"

namespace pingpose::mavlink::test {

// 00 01 02 ... 1f.
inline SigningKey exampleKey() {
  SigningKey k;
  for (std::size_t i = 0; i < k.secret.size(); ++i) k.secret[i] = static_cast<std::uint8_t>(i);
  return k;
}

// 2024-06-01 00:00:00 UTC.
inline constexpr std::uint64_t kTestNowUs = 1717200000ull * 1000000ull;

inline std::uint64_t mix(std::uint64_t k) {
  k += 0x9E3779B97F4A7C15ull;
  k = (k ^ (k >> 30)) * 0xBF58476D1CE4E5B9ull;
  k = (k ^ (k >> 27)) * 0x94D049BB133111EBull;
  return k ^ (k >> 31);
}

// Sets every field (every array element) to a non-zero value drawn from seed and the field's
// position: integers over their whole range, floats k/64 (exact in float and in decimal),
// chars letters.
struct Filler {
  std::uint64_t k;

  template <class T>
  void base(const char*, T& v) {
    fill(v);
  }
  template <class T>
  void extension(const char*, T& v) {
    fill(v);
  }
  template <class T>
  void fill(T& v) {
    if constexpr (FieldShape<T>::kCount != 0) {
      for (auto& e : v) fill(e);
    } else {
      const std::uint64_t r = mix(++k);
      if constexpr (std::is_same_v<T, char>) {
        v = static_cast<char>('A' + r % 26);
      } else if constexpr (std::is_floating_point_v<T>) {
        const auto n = static_cast<std::int64_t>(r % 20001) - 10000;
        v = static_cast<T>(n == 0 ? 0.5 : static_cast<double>(n) / 64.0);
      } else {
        v = static_cast<T>(r | 1);
      }
    }
  }
};

template <class Msg>
Msg filled(std::uint64_t seed) {
  Msg m{};
  Filler f{seed * 1000};
  Msg::visitFields(f, m);
  return m;
}

// A Packet with its payload copied, to outlive the callback.
struct Received {
  Packet packet;
  std::vector<std::uint8_t> payload;
};
template <class Msg>
std::optional<Msg> decodeAs(const Received& r) {
  Packet p = r.packet;
  p.payload = r.payload;
  return decode<Msg>(p);
}

// Sets field number `target` (in wire order) with a Filler; counts the fields in `at`.
struct SetOneField {
  int target;
  int at = 0;
  Filler filler{77};
  template <class T>
  void base(const char* name, T& member) {
    extension(name, member);
  }
  template <class T>
  void extension(const char*, T& member) {
    if (at++ == target) filler.fill(member);
  }
};

inline std::vector<Received> parseAll(Parser& parser, std::span<const std::uint8_t> bytes,
                                      std::uint64_t now_us = kTestNowUs) {
  std::vector<Received> out;
  parser.feed(bytes, now_us, [&](const Packet& p) {
    out.push_back({p, std::vector<std::uint8_t>(p.payload.begin(), p.payload.end())});
  });
  return out;
}

}  // namespace pingpose::mavlink::test
