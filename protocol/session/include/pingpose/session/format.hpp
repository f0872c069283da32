#pragma once
// Byte-level constants of the session file format (docs/session-format.md): an append-only
// file of length-prefixed, CRC-checked records after a versioned header. Little-endian.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace pingpose::session {

// "\x89PPSES\r\n": the high byte and CR LF catch 7-bit and text-mode mangling, as in PNG.
inline constexpr std::array<std::uint8_t, 8> kFileMagic = {0x89, 'P', 'P',  'S',
                                                           'E',  'S', '\r', '\n'};
inline constexpr std::uint16_t kFormatVersion = 1;
// Fixed part of the header before the writer strings: magic, version, header size, flags,
// created time.
inline constexpr std::size_t kHeaderFixedBytes = 24;
// length (4) + type (1) + time (8) before the payload, CRC (4) after it.
inline constexpr std::size_t kRecordPrefixBytes = 13;
inline constexpr std::size_t kRecordOverheadBytes = 17;
// A length field above this is corruption: no record type needs more (a thumbnail blob is at
// most 1 MiB, metadata holds a few text files).
inline constexpr std::uint32_t kMaxRecordLength = 8u << 20;

enum class RecordType : std::uint8_t {
  kMetadata = 1,        // YAML mapping of string keys to string values (UTF-8)
  kDatagram = 2,        // a received datagram exactly as on the wire, with its source
  kMessage = 3,         // a message as protocol::encodeUnsigned writes it (header + payload)
  kThumbnail = 4,       // a thumbnail in the protocol's blob layout (u48 time, u16 w, u16 h, JPEG)
  kCommand = 5,         // a sent command, as kMessage
  kCommandTimeout = 6,  // u32 command id: the sender gave up without an ack
  kGainChange = 7,      // see GainChange
  kNote = 8,            // free text the operator typed (UTF-8)
};
inline constexpr std::uint8_t kMaxKnownRecordType = 8;
const char* toString(RecordType type);

// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320: the zlib/MCAP one). crc32Update
// continues a running value started with kCrc32Init; crc32Final finishes it.
inline constexpr std::uint32_t kCrc32Init = 0xFFFFFFFFu;
std::uint32_t crc32Update(std::uint32_t state, std::span<const std::uint8_t> bytes);
inline std::uint32_t crc32Final(std::uint32_t state) {
  return state ^ 0xFFFFFFFFu;
}
inline std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  return crc32Final(crc32Update(kCrc32Init, bytes));
}

// The file header.
struct FileHeader {
  std::uint16_t version = kFormatVersion;
  std::uint32_t flags = 0;           // reserved, 0
  std::int64_t created_unix_us = 0;  // UTC wall clock when session time 0 was taken
  std::string writer_name;           // e.g. "pingpose-ctl", "pingpose-agent" (<= 255 bytes)
  std::string writer_version;        // e.g. "0.1.0" (<= 255 bytes)
};

// Where the agent writes its onboard logs by default and the ground station's log browser
// looks for them: $XDG_STATE_HOME/pingpose/logs, else ~/.local/state/pingpose/logs, else
// ./pingpose/logs.
std::string defaultOnboardLogFolder();

}  // namespace pingpose::session
