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
// A random, non-zero session id (the agent's, one per run).
std::uint64_t randomSessionId();
// A session id as people read it: 16 lower-case hex digits.
std::string sessionIdText(std::uint64_t session_id);

// Seals outgoing datagrams of one sender: sequence numbers and strictly increasing stamps.
class Signer {
 public:
  Signer(const Key& key, std::uint16_t sender_id);
  // Encodes message with the next sequence number and stamp = max(now_stamp_10us,
  // last + 1), appends the tag; returns the datagram size (0 if out is too small).
  // bind_session: set header flag bit 0 and sign the receiver's session id in front of the
  // bytes (PROTOCOL.md, "Sessions"), so the datagram is void in any other run of the agent.
  std::size_t seal(const Message& message, std::uint64_t now_stamp_10us,
                   std::span<std::uint8_t> out,
                   std::optional<std::uint64_t> bind_session = std::nullopt);
  // As above with a caller-kept sequence number (the agent numbers datagrams per ground
  // station, so each can compute its own loss from gaps).
  std::size_t sealNumbered(const Message& message, std::uint64_t now_stamp_10us,
                           std::span<std::uint8_t> out, std::uint16_t sequence,
                           std::optional<std::uint64_t> bind_session = std::nullopt);
  std::uint16_t senderId() const { return sender_id_; }
  std::uint64_t lastStamp() const { return last_stamp_; }

 private:
  Key key_;
  std::uint16_t sender_id_;
  std::uint16_t sequence_ = 0;
  std::uint64_t last_stamp_ = 0;
};

// Computes the 8-byte tag of header + payload, with the receiver's session id (8 bytes,
// little-endian) in front when the datagram is bound to one.
std::array<std::uint8_t, kTagBytes> computeTag(const Key& key,
                                               std::span<const std::uint8_t> signed_bytes,
                                               std::optional<std::uint64_t> session = std::nullopt);

struct VerifierConfig {
  // A sender not seen before is accepted only if its stamp is at most this old relative to
  // the local wall clock (MAVLink's one-minute rule); <= 0 accepts any first stamp.
  double max_new_sender_age_s = 60.0;
  // A stamp further than this ahead of the local wall clock is dropped (kFutureStamp), so a
  // far-future stamp cannot lock its sender out; <= 0 disables the check.
  double max_future_s = 10.0;
  std::size_t max_senders = 256;  // replay-window table size
  std::optional<std::string> validate() const;
};

struct Verified {
  DropReason reason = DropReason::kNone;  // kNone: datagram is valid
  std::optional<Datagram> datagram;
  // Set once the header parsed (also for most drops), for notices and counters.
  std::optional<Header> header;
  bool bound = false;  // the tag covered the receiver's session id (header flag bit 0)
  // kMalformed command whose tag, stamp, id and kind were good: why its arguments were
  // refused, naming the argument (it is answered with a rejected ack), with its id and kind.
  std::string malformed_command;
  std::uint32_t malformed_command_id = 0;
  std::uint8_t malformed_command_kind = 0;
};

// Checks incoming datagrams: size, magic, version, tag, then the sender's replay window;
// the window advances for a datagram whose tag and stamp were good (also when its payload
// then does not parse: it was authentic, and it was answered).
class Verifier {
 public:
  explicit Verifier(const Key& key, VerifierConfig config = {});
  // own_session: this receiver's session id; datagrams flagged as bound are checked against
  // it (without one, a bound datagram fails as kBadTag).
  Verified open(std::span<const std::uint8_t> datagram, std::uint64_t now_stamp_10us,
                std::optional<std::uint64_t> own_session = std::nullopt);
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
