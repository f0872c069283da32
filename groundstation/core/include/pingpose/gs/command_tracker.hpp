#pragma once
// Every command this ground station sent and what became of it, fed by CommandUpdate items:
// sent -> accepted | rejected (reason) | in progress -> done | rejected, or timed out (no
// ack after the link's retries).
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "pingpose/gs/telemetry.hpp"

namespace pingpose::gs {

enum class CommandPhase { kSent, kAccepted, kInProgress, kDone, kRejected, kTimedOut };
const char* toString(CommandPhase phase);
// True for phases after which nothing more arrives.
bool isFinal(CommandPhase phase);

struct CommandRecord {
  std::uint64_t ticket = 0;
  std::uint32_t command_id = 0;
  protocol::CommandKind kind = protocol::CommandKind::kArm;
  std::string description;
  CommandPhase phase = CommandPhase::kSent;
  std::string reason;  // the latest ack's reason (rejection reason or progress text)
};

class CommandTracker {
 public:
  explicit CommandTracker(std::size_t max_records = 500) : max_records_(max_records) {}

  void apply(const CommandUpdate& update);
  // Newest last.
  const std::deque<CommandRecord>& records() const { return records_; }
  const CommandRecord* find(std::uint64_t ticket) const;
  // The newest record of that kind, if any.
  const CommandRecord* latest(protocol::CommandKind kind) const;
  std::uint64_t version() const { return version_; }

 private:
  CommandRecord* findMutable(std::uint64_t ticket);
  std::size_t max_records_;
  std::deque<CommandRecord> records_;
  std::uint64_t version_ = 0;
};

// One line for a command log, e.g. "take_off 0.80 m: rejected (not armed)".
std::string describe(const CommandRecord& record);
// Short text of a command's arguments, e.g. "take_off 0.80 m".
std::string describe(const protocol::CommandBody& body);

}  // namespace pingpose::gs
