#include "pingpose/session/format.hpp"

#include <array>
#include <cstdlib>
#include <filesystem>

namespace pingpose::session {

namespace {

// Slicing-by-8 tables: eight bytes per step without CPU-specific code (the agent runs on
// ARM; speed in docs/session-format.md).
constexpr std::array<std::array<std::uint32_t, 256>, 8> makeTables() {
  std::array<std::array<std::uint32_t, 256>, 8> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (std::uint32_t i = 0; i < 256; ++i)
    for (int s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
  return t;
}
constexpr auto kTables = makeTables();

}  // namespace

std::uint32_t crc32Update(std::uint32_t c, std::span<const std::uint8_t> bytes) {
  const std::uint8_t* p = bytes.data();
  std::size_t n = bytes.size();
  while (n >= 8) {
    const std::uint32_t lo =
        c ^ (static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
             static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24);
    c = kTables[7][lo & 0xFF] ^ kTables[6][(lo >> 8) & 0xFF] ^ kTables[5][(lo >> 16) & 0xFF] ^
        kTables[4][lo >> 24] ^ kTables[3][p[4]] ^ kTables[2][p[5]] ^ kTables[1][p[6]] ^
        kTables[0][p[7]];
    p += 8;
    n -= 8;
  }
  while (n--) c = kTables[0][(c ^ *p++) & 0xFF] ^ (c >> 8);
  return c;
}

const char* toString(RecordType type) {
  switch (type) {
    case RecordType::kMetadata:
      return "metadata";
    case RecordType::kDatagram:
      return "datagram";
    case RecordType::kMessage:
      return "message";
    case RecordType::kThumbnail:
      return "thumbnail";
    case RecordType::kCommand:
      return "command";
    case RecordType::kCommandTimeout:
      return "command_timeout";
    case RecordType::kGainChange:
      return "gain_change";
    case RecordType::kNote:
      return "note";
  }
  return "unknown";
}

std::string defaultOnboardLogFolder() {
  std::filesystem::path base(".");
  if (const char* x = std::getenv("XDG_STATE_HOME"); x && *x)
    base = x;
  else if (const char* h = std::getenv("HOME"); h && *h)
    base = std::filesystem::path(h) / ".local" / "state";
  return (base / "pingpose" / "logs").string();
}

}  // namespace pingpose::session
