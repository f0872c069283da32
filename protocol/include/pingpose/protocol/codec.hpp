#pragma once
// Byte-level codec of PROTOCOL.md: pure functions on byte spans, no sockets, no crypto (the
// tag is appended and checked by auth.hpp). Little-endian throughout.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "pingpose/protocol/messages.hpp"

namespace pingpose::protocol {

inline constexpr std::uint8_t kMagic = 0xB5;
inline constexpr std::size_t kHeaderBytes = 14;
inline constexpr std::size_t kTagBytes = 8;
inline constexpr std::size_t kMaxPayloadBytes = kMaxDatagramBytes - kHeaderBytes - kTagBytes;
inline constexpr std::size_t kMaxAckReasonBytes = 255;
inline constexpr std::size_t kFragmentHeaderBytes = 16;
inline constexpr std::size_t kMaxFragmentData = kMaxPayloadBytes - kFragmentHeaderBytes;

struct Header {
  std::uint8_t version = kProtocolVersion;
  MessageType type = MessageType::kHeartbeat;
  std::uint8_t flags = 0;  // bit 0: the tag is bound to the receiver's session; others 0
  std::uint16_t sender_id = 0;
  std::uint16_t sequence = 0;
  std::uint64_t stamp_10us = 0;  // signing time stamp: 10 us units since 2015-01-01 UTC, 48 bits
};

// Why a datagram was dropped. kNone means accepted.
enum class DropReason : std::uint8_t {
  kNone = 0,
  kTooShort,  // shorter than header + tag
  kTooLong,   // longer than kMaxDatagramBytes
  kBadMagic,
  kBadVersion,
  kBadTag,     // HMAC mismatch: unauthenticated or corrupted
  kReplayed,   // stamp not newer than the sender's last accepted one (or too old)
  kMalformed,  // authenticated but the payload does not parse
  kUnknownType,
  kUnexpected,   // well-formed but not a message this side takes (e.g. a command to a GS)
  kFutureStamp,  // stamp further ahead of the receiver's wall clock than it allows
  kUnbound,      // a command (or a flagged datagram) not bound to the receiver's session
};
inline constexpr int kDropReasonCount = 12;
inline constexpr std::uint8_t kHeaderFlagBound = 0x01;
const char* toString(DropReason reason);

// LinkStats' field list (messages.hpp, "Field lists"): the count of dropped counters sits
// after ground_stations on the wire, the counters themselves at the end.
template <class V, class M>
void visitFields(V& v, M& l) requires std::is_same_v<std::remove_const_t<M>, LinkStats> {
  v.time(kAgentTimeField, l.time_us);
  v.integer({.key = "ground_stations"}, l.ground_stations);
  v.count({.key = "dropped"}, l.dropped);
  v.integer({.key = "received"}, l.received);
  v.integer({.key = "accepted"}, l.accepted);
  v.integer({.key = "duplicate_commands"}, l.duplicate_commands);
  v.counters({.key = "dropped"}, l.dropped, kDropReasonCount - 1,
             [](std::size_t i) { return toString(static_cast<DropReason>(i + 1)); });
}

struct Datagram {
  Header header;
  Message message;
};

// Writes header and payload (no tag) into out; returns the bytes written, 0 if out is too
// small. header.type is taken from the message. Strings are truncated to fit one datagram.
std::size_t encodeUnsigned(const Header& header, const Message& message,
                           std::span<std::uint8_t> out);

// Parses the 14-byte header (magic and version checked; accept_legacy also takes version 1,
// for old session files). bytes may be longer.
std::optional<Header> decodeHeader(std::span<const std::uint8_t> bytes, DropReason* why = nullptr,
                                   bool accept_legacy = false);

// Parses header + payload (the tag already stripped). Never reads outside bytes; a payload
// whose length does not match its type's layout is kMalformed. For a command whose id and
// kind parse but whose arguments do not, *error says why, naming the argument (the agent
// answers it with a rejected ack).
std::optional<Datagram> decodeUnsigned(std::span<const std::uint8_t> bytes,
                                       DropReason* why = nullptr, std::string* error = nullptr,
                                       bool accept_legacy = false);

// IEEE 754 binary16 conversion used for PID and vehicle-command terms (round to nearest even,
// overflow to infinity, NaN kept).
std::uint16_t floatToHalf(float value);
float halfToFloat(std::uint16_t half);

// Hex helpers for documents and tests ("b5 01 ..." or "b501..."; whitespace ignored).
std::string toHex(std::span<const std::uint8_t> bytes, bool spaced = true);
std::optional<std::vector<std::uint8_t>> fromHex(std::string_view hex);

}  // namespace pingpose::protocol
