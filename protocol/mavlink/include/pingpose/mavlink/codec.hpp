#pragma once
// MAVLink 2 framing (MAVLink 1 frames are accepted on receive), X.25 CRC with CRC_EXTRA and
// MAVLink 2 message signing (docs/mavlink.md). The parser and encoder allocate nothing per
// message: the parser keeps at most one partial frame in a fixed buffer, the encoder appends
// to a caller's vector (no allocation once its capacity suffices).
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <type_traits>
#include <vector>

#include "pingpose/mavlink/messages.hpp"
#include "pingpose/mavlink/wire.hpp"

namespace pingpose::mavlink {

inline constexpr std::uint8_t kMagicV1 = 0xFE;
inline constexpr std::uint8_t kMagicV2 = 0xFD;
inline constexpr std::size_t kHeaderBytesV1 = 6;
inline constexpr std::size_t kHeaderBytesV2 = 10;
inline constexpr std::size_t kCrcBytes = 2;
inline constexpr std::size_t kSignatureBytes = 13;  // link id, 48-bit timestamp, 48-bit hash
inline constexpr std::size_t kMaxFrameBytes =
    kHeaderBytesV2 + kMaxPayloadBytes + kCrcBytes + kSignatureBytes;
inline constexpr std::uint8_t kIncompatSigned = 0x01;  // the only incompat flag defined
// The signing clock: 10 us units since 2015-01-01 00:00 UTC.
inline constexpr std::uint64_t kSigningEpochUnixUs = 1420070400ull * 1000000ull;
// A new signing stream's first timestamp may be this far behind the local one (1 minute).
inline constexpr std::uint64_t kNewStreamWindow = 60ull * 100000ull;
inline constexpr std::size_t kMaxSigningStreams = 64;

// now_unix_us on the signing clock (0 before 2015).
constexpr std::uint64_t signingTimestamp(std::uint64_t now_unix_us) {
  return now_unix_us <= kSigningEpochUnixUs ? 0 : (now_unix_us - kSigningEpochUnixUs) / 10;
}

struct SigningKey {
  std::array<std::uint8_t, 32> secret{};
};
// 64 hex characters (either case) -> key; nullopt otherwise.
std::optional<SigningKey> parseSigningKeyHex(std::string_view hex);

// One frame that passed the CRC (and, with a key set, signature) checks; valid only during
// the on_packet callback.
struct Packet {
  std::uint8_t version = 2;  // 1 or 2
  std::uint8_t incompat_flags = 0, compat_flags = 0;
  std::uint8_t seq = 0, system_id = 0, component_id = 0;
  std::uint32_t msg_id = 0;
  // Zero-extended to the message's full (extensions included) length; a longer received
  // payload (a newer message definition) keeps its extra bytes.
  std::span<const std::uint8_t> payload;
  bool is_signed = false;
  std::uint8_t link_id = 0;
  std::uint64_t signature_timestamp = 0;  // 10 us units since 2015-01-01 00:00 UTC
};

// The message if p.msg_id == Msg::kId, else nullopt.
template <class Msg>
std::optional<Msg> decode(const Packet& p) {
  if (p.msg_id != Msg::kId) return std::nullopt;
  return decodePayload<Msg>(p.payload);
}

struct ParserStats {
  std::uint64_t frames_ok = 0, crc_errors = 0, unknown_ids = 0, bad_signatures = 0, replayed = 0,
                unsigned_rejected = 0, incompat_rejected = 0, bytes_dropped = 0;
  // Signed frames of a new stream refused because kMaxSigningStreams streams are known.
  std::uint64_t streams_full = 0;
};

class Parser {
 public:
  // key set: a signed frame must carry a valid signature and pass the MAVLink 2 replay rules
  // (per (system, component, link id) stream a timestamp greater than the last accepted one;
  // a new stream's timestamp not more than 1 minute behind the local one; the local
  // timestamp is the max of the clock and every accepted timestamp). require_signed (with a
  // key): unsigned frames (MAVLink 1 ones too) are dropped and counted. No key: signed frames
  // are accepted without checking their signature. The replay state survives a key change.
  void setSigning(std::optional<SigningKey> key, bool require_signed = true);

  // Feeds received bytes (a serial stream or one UDP datagram; a frame may span calls).
  // Calls on_packet(const Packet&) for each good frame in order. Resynchronises on the next
  // magic byte after garbage or a bad frame. now_unix_us: the local clock for the signing
  // rules. MAVLink 1 frames (0xFE) are accepted. Unknown message ids cannot be CRC-checked
  // (no CRC_EXTRA): dropped and counted; a MAVLink 2 one is skipped whole when the next
  // MAVLink 2 header follows it (so it waits for 3 more bytes), else rescanned like garbage.
  // Unknown incompat flag bits: dropped and counted. The error counters count false starts
  // (magic bytes inside garbage or a bad frame) too. on_packet must not feed this parser.
  template <class Fn>
  void feed(std::span<const std::uint8_t> bytes, std::uint64_t now_unix_us, Fn&& on_packet) {
    using F = std::remove_reference_t<Fn>;
    feedBytes(
        bytes, now_unix_us, [](void* fn, const Packet& p) { (*static_cast<F*>(fn))(p); },
        const_cast<void*>(static_cast<const void*>(std::addressof(on_packet))));
  }

  const ParserStats& stats() const { return stats_; }
  // Bytes of a partial frame held for the next feed().
  std::size_t pendingBytes() const { return pending_len_; }
  // Drops a partial frame: the end of a UDP datagram, where a frame cannot go on in the next
  // one (a cut or lying frame would otherwise swallow the next datagram's start).
  void discardPending() {
    stats_.bytes_dropped += pending_len_;
    pending_len_ = 0;
  }

 private:
  using Sink = void (*)(void*, const Packet&);
  struct Outcome {
    std::size_t consumed = 0;  // 0: the frame is not complete yet
    bool accepted = false;
  };
  struct Stream {
    std::uint8_t system_id = 0, component_id = 0, link_id = 0;
    std::uint64_t timestamp = 0;
  };

  void feedBytes(std::span<const std::uint8_t> bytes, std::uint64_t now_unix_us, Sink sink,
                 void* fn);
  std::size_t scan(std::span<const std::uint8_t> data, std::uint64_t now_unix_us, Sink sink,
                   void* fn);
  Outcome frame(std::span<const std::uint8_t> data, std::uint64_t now_unix_us, Sink sink, void* fn);
  enum class Signature { kGood, kBad, kRefused };  // kRefused: good but replayed / no room
  Signature checkSignature(std::span<const std::uint8_t> frame, std::uint64_t now_unix_us);

  std::optional<SigningKey> key_;
  bool require_signed_ = false;
  std::array<Stream, kMaxSigningStreams> streams_{};
  std::size_t stream_count_ = 0;
  std::uint64_t local_timestamp_ = 0;
  // What scan() left: at most one frame and 2 bytes, so the rest of that frame always fits.
  std::array<std::uint8_t, 2 * kMaxFrameBytes> pending_{};
  std::size_t pending_len_ = 0;
  std::array<std::uint8_t, kMaxPayloadBytes> payload_{};
  ParserStats stats_;
};

class Encoder {
 public:
  Encoder(std::uint8_t system_id, std::uint8_t component_id)
      : system_id_(system_id), component_id_(component_id) {}
  void setSigning(std::optional<SigningKey> key, std::uint8_t link_id = 0);

  // Appends one MAVLink 2 frame to *out: trailing zero bytes of the payload truncated (at
  // least 1 byte kept), seq incremented per frame, signed when a key is set (timestamp from
  // now_unix_us, strictly increasing even if the clock is not).
  template <class Msg>
  void encode(const Msg& m, std::uint64_t now_unix_us, std::vector<std::uint8_t>* out) {
    std::array<std::uint8_t, kMaxPayloadBytes> payload;
    const std::size_t n = encodePayload(m, payload);
    appendFrame(Msg::kId, Msg::kCrcExtra, {payload.data(), n}, now_unix_us, out);
  }

  // The seq of the next frame.
  std::uint8_t nextSeq() const { return seq_; }
  // The signing timestamp of the last signed frame (0 before the first).
  std::uint64_t lastSignatureTimestamp() const { return last_timestamp_; }

 private:
  void appendFrame(std::uint32_t msg_id, std::uint8_t crc_extra,
                   std::span<const std::uint8_t> payload, std::uint64_t now_unix_us,
                   std::vector<std::uint8_t>* out);

  std::uint8_t system_id_, component_id_;
  std::uint8_t seq_ = 0;
  std::optional<SigningKey> key_;
  std::uint8_t link_id_ = 0;
  std::uint64_t last_timestamp_ = 0;
};

// The 6-byte signature of a signed MAVLink 2 frame: the first 48 bits of
// SHA-256(secret + frame up to and including the signature's timestamp).
std::array<std::uint8_t, 6> frameSignature(const SigningKey& key,
                                           std::span<const std::uint8_t> frame_to_timestamp);

}  // namespace pingpose::mavlink
