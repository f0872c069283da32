#pragma once
// Payload types of session records that are not protocol messages, with their encodings.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pingpose/protocol/codec.hpp"
#include "pingpose/protocol/messages.hpp"

namespace pingpose::session {

// Where a received datagram came from (IPv4 or IPv6, as the socket reported it).
struct SourceAddress {
  std::uint8_t family = 4;            // 4 or 6
  std::array<std::uint8_t, 16> ip{};  // IPv4 in the first 4 bytes, network order
  std::uint16_t port = 0;
  std::string toString() const;  // "1.2.3.4:5" or "[::1]:5"
  static SourceAddress ipv4(std::array<std::uint8_t, 4> ip, std::uint16_t port);
};

// An operator's gain change (the GUI's gains panel), separate from the set_gains command it
// caused so that replay shows what the operator meant even if the command was lost.
struct GainChange {
  std::uint32_t command_id = 0;  // the set_gains command that carried it, 0 if none
  protocol::SetGainsCmd gains;
};
inline constexpr std::size_t kGainChangeBytes = 4 + 1 + 1 + 6 * 8;

// Session metadata: string keys to string values. Well-known keys (docs/session-format.md):
// role ("ground_station" or "onboard"), agent_version, host, agent_address, config (the agent's
// YAML), camera_file, camera (its text), pattern_file, pattern (its text), started_utc.
using Metadata = std::map<std::string, std::string>;
std::string metadataToYaml(const Metadata& metadata);
// Empty optional for text that is not a YAML mapping of scalars.
std::optional<Metadata> metadataFromYaml(std::string_view yaml);

// Fixed-layout encodings (little-endian); decoders never read outside bytes.
void encodeGainChange(const GainChange& change, std::span<std::uint8_t, kGainChangeBytes> out);
std::optional<GainChange> decodeGainChange(std::span<const std::uint8_t> bytes);

// kDatagram payload: u8 family, 16 bytes address, u16 port, u8 drop reason (0: the link
// accepted it), then the datagram.
inline constexpr std::size_t kDatagramPrefixBytes = 20;

}  // namespace pingpose::session
