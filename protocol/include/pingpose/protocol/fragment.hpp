#pragma once
// Generic fragmentation of blobs (thumbnails, config text) larger than one datagram, and
// their reassembly. A transfer whose fragments do not all arrive is dropped.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "pingpose/protocol/messages.hpp"

namespace pingpose::protocol {

inline constexpr std::uint32_t kMaxBlobBytes = 1u << 20;
inline constexpr std::uint16_t kMaxFragments = 1024;

// Splits blob into fragments of at most max_data bytes each (default: what fits in one
// datagram). Empty if the blob is larger than kMaxBlobBytes.
std::vector<Fragment> splitBlob(ContentType content, std::uint16_t transfer_id,
                                std::span<const std::uint8_t> blob, std::size_t max_data = 0);

// Blob layouts (PROTOCOL.md, "Fragment").
std::vector<std::uint8_t> encodeThumbnailBlob(const Thumbnail& thumbnail);
std::optional<Thumbnail> decodeThumbnailBlob(std::span<const std::uint8_t> blob);
std::vector<std::uint8_t> encodeConfigBlob(const ConfigText& config);
std::optional<ConfigText> decodeConfigBlob(std::span<const std::uint8_t> blob);

struct ReassemblyStats {
  std::uint64_t completed = 0;
  std::uint64_t dropped_incomplete = 0;  // superseded by a newer transfer or timed out
  std::uint64_t rejected_fragments = 0;  // inconsistent with their transfer
};

// Collects fragments per (sender, content, transfer id). At most one transfer per
// (sender, content) is in flight: a fragment of a newer transfer drops the older one.
class Reassembler {
 public:
  using Clock = std::chrono::steady_clock;
  explicit Reassembler(std::chrono::milliseconds timeout = std::chrono::milliseconds(1000))
      : timeout_(timeout) {}
  // Returns the blob when this fragment completes its transfer.
  std::optional<std::vector<std::uint8_t>> add(std::uint16_t sender_id, const Fragment& fragment,
                                               Clock::time_point now);
  // Drops transfers not completed within the timeout.
  void expire(Clock::time_point now);
  const ReassemblyStats& stats() const { return stats_; }
  std::size_t inFlight() const { return transfers_.size(); }

 private:
  struct Transfer {
    std::uint16_t transfer_id = 0;
    std::uint16_t count = 0;
    std::uint32_t total_size = 0;
    std::uint16_t received = 0;
    std::vector<bool> have;
    std::vector<std::uint8_t> data;
    Clock::time_point started;
  };
  std::chrono::milliseconds timeout_;
  std::map<std::pair<std::uint16_t, std::uint8_t>, Transfer> transfers_;
  std::map<std::pair<std::uint16_t, std::uint8_t>, std::uint16_t> newest_id_;
  ReassemblyStats stats_;
};

}  // namespace pingpose::protocol
