#pragma once
// Authentication (PROTOCOL.md, "Authentication"): HMAC-SHA256 with a pre-shared 32-byte key
// over header + payload, truncated to 8 bytes, plus a strictly increasing per-sender 48-bit
// time stamp (MAVLink 2 signing rules). No sockets here.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>

#include "pingpose/common/result.hpp"
#include "pingpose/protocol/codec.hpp"

namespace pingpose::protocol {

inline constexpr std::size_t kKeyBytes = 32;
using Key = std::array<std::uint8_t, kKeyBytes>;

// $XDG_CONFIG_HOME/pingpose/link.key, else $HOME/.config/pingpose/link.key, else ./link.key.
std::string defaultKeyPath();

// Reads the key file: 32 raw bytes, or 64 hex digits (optionally followed by a newline).
// If the file does not exist it is created with mode 0600 (parent directories 0700) holding
// 32 random bytes. Refuses, with a message naming the file, a file with any group/other
// permission bits, a file of the wrong size, or one that cannot be read.
Result<Key> loadOrCreateKeyFile(const std::string& path);
// As above but never creates the file.
Result<Key> loadKeyFile(const std::string& path);

// Wall-clock signing stamp: 10 us units since 2015-01-01T00:00:00Z.
std::uint64_t wallClockStamp10us();
// A random sender id in [1, 65535] (0 is reserved).
std::uint16_t randomSenderId();

// Seals outgoing datagrams of one sender: sequence numbers and strictly increasing stamps.
class Signer {
 public:
  Signer(const Key& key, std::uint16_t sender_id);
  // Encodes message with the next sequence number and stamp = max(now_stamp_10us,
  // last + 1), appends the tag; returns the datagram size (0 if out is too small).
  std::size_t seal(const Message& message, std::uint64_t now_stamp_10us,
                   std::span<std::uint8_t> out);
  // As above with a caller-kept sequence number (the agent numbers datagrams per ground
  // station, so each can compute its own loss from gaps).
  std::size_t seal(const Message& message, std::uint64_t now_stamp_10us,
                   std::span<std::uint8_t> out, std::uint16_t sequence);
  std::uint16_t senderId() const { return sender_id_; }
  std::uint64_t lastStamp() const { return last_stamp_; }

 private:
  Key key_;
  std::uint16_t sender_id_;
  std::uint16_t sequence_ = 0;
  std::uint64_t last_stamp_ = 0;
};

// Computes the 8-byte tag of header + payload.
std::array<std::uint8_t, kTagBytes> computeTag(const Key& key,
                                               std::span<const std::uint8_t> signed_bytes);

struct VerifierConfig {
  // A sender not seen before is accepted only if its stamp is at most this old relative to
  // the local wall clock (MAVLink's one-minute rule); <= 0 accepts any first stamp.
  double max_new_sender_age_s = 60.0;
  std::size_t max_senders = 256;  // replay-window table size
  std::optional<std::string> validate() const;
};

struct Verified {
  DropReason reason = DropReason::kNone;  // kNone: datagram is valid
  std::optional<Datagram> datagram;
};

// Checks incoming datagrams: size, magic, version, tag, then the sender's replay window;
// the window advances only for a datagram that passed every check.
class Verifier {
 public:
  explicit Verifier(const Key& key, VerifierConfig config = {});
  Verified open(std::span<const std::uint8_t> datagram, std::uint64_t now_stamp_10us);
  std::size_t senderCount() const { return last_stamp_.size(); }

 private:
  Key key_;
  VerifierConfig config_;
  std::unordered_map<std::uint16_t, std::uint64_t> last_stamp_;
  // Stamps up to this were accepted from senders since evicted: a new sender must be newer,
  // so eviction never reopens a replay.
  std::uint64_t evicted_floor_ = 0;
};

}  // namespace pingpose::protocol
