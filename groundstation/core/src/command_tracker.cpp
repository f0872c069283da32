#include "pingpose/gs/command_tracker.hpp"

#include <cstdio>
#include <type_traits>

namespace pingpose::gs {

const char* toString(CommandPhase phase) {
  switch (phase) {
    case CommandPhase::kSent:
      return "sent";
    case CommandPhase::kAccepted:
      return "accepted";
    case CommandPhase::kInProgress:
      return "in progress";
    case CommandPhase::kDone:
      return "done";
    case CommandPhase::kRejected:
      return "rejected";
    case CommandPhase::kTimedOut:
      return "no answer";
  }
  return "?";
}

bool isFinal(CommandPhase phase) {
  return phase == CommandPhase::kAccepted || phase == CommandPhase::kDone ||
         phase == CommandPhase::kRejected || phase == CommandPhase::kTimedOut;
}

CommandRecord* CommandTracker::findMutable(std::uint64_t ticket) {
  for (auto it = records_.rbegin(); it != records_.rend(); ++it)
    if (it->ticket == ticket) return &*it;
  return nullptr;
}

const CommandRecord* CommandTracker::find(std::uint64_t ticket) const {
  for (auto it = records_.rbegin(); it != records_.rend(); ++it)
    if (it->ticket == ticket) return &*it;
  return nullptr;
}

const CommandRecord* CommandTracker::latest(protocol::CommandKind kind) const {
  for (auto it = records_.rbegin(); it != records_.rend(); ++it)
    if (it->kind == kind) return &*it;
  return nullptr;
}

void CommandTracker::apply(const CommandUpdate& update) {
  CommandRecord* record = findMutable(update.ticket);
  if (update.phase == CommandUpdate::Phase::kSent) {
    if (!record) {
      records_.push_back({});
      record = &records_.back();
      if (records_.size() > max_records_) {
        records_.pop_front();
        record = &records_.back();
      }
    }
    record->ticket = update.ticket;
    record->command_id = update.command_id;
    record->kind = update.kind;
    record->description = update.description;
    record->phase = CommandPhase::kSent;
    ++version_;
    return;
  }
  if (!record) return;  // an update of a command evicted from the log
  if (update.phase == CommandUpdate::Phase::kTimedOut) {
    // A late ack may still have arrived first; a timeout never overrides an answer.
    if (record->phase == CommandPhase::kSent) {
      record->phase = CommandPhase::kTimedOut;
      record->reason = "no acknowledgement after all retries";
      ++version_;
    }
    return;
  }
  CommandPhase phase = CommandPhase::kSent;
  switch (update.ack.status) {
    case protocol::AckStatus::kAccepted:
      phase = CommandPhase::kAccepted;
      break;
    case protocol::AckStatus::kRejected:
      phase = CommandPhase::kRejected;
      break;
    case protocol::AckStatus::kInProgress:
      phase = CommandPhase::kInProgress;
      break;
    case protocol::AckStatus::kDone:
      phase = CommandPhase::kDone;
      break;
  }
  // Repeats of an older status (answers to retries) must not move a command backwards.
  if (isFinal(record->phase) && record->phase != CommandPhase::kTimedOut) return;
  if (record->phase == CommandPhase::kInProgress && phase == CommandPhase::kAccepted) return;
  if (record->phase == phase && record->reason == update.ack.reason) return;
  record->phase = phase;
  record->reason = update.ack.reason;
  ++version_;
}

std::string describe(const CommandRecord& record) {
  std::string s = record.description + ": " + toString(record.phase);
  if (!record.reason.empty()) s += " (" + record.reason + ")";
  return s;
}

std::string describe(const protocol::CommandBody& body) {
  char buf[200];
  std::visit(
      [&buf](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, protocol::TakeOffCmd>) {
          std::snprintf(buf, sizeof buf, "take_off %.2f m", c.height_m);
        } else if constexpr (std::is_same_v<T, protocol::SetSetpointCmd>) {
          std::snprintf(buf, sizeof buf, "set_setpoint (%.2f, %.2f, %.2f) m, yaw %.1f deg", c.x_m,
                        c.y_m, c.z_m, c.yaw_rad * 180.0 / 3.14159265358979323846);
        } else if constexpr (std::is_same_v<T, protocol::SetGainsCmd>) {
          std::snprintf(buf, sizeof buf, "set_gains %s kp %.4g ki %.4g kd %.4g",
                        protocol::toString(c.axis), c.kp, c.ki, c.kd);
        } else if constexpr (std::is_same_v<T, protocol::SetThumbnailsCmd>) {
          std::snprintf(buf, sizeof buf, "set_thumbnails %.1f Hz %ux%u", c.rate_hz,
                        static_cast<unsigned>(c.width_px), static_cast<unsigned>(c.height_px));
        } else if constexpr (std::is_same_v<T, protocol::SimulatorCmd>) {
          constexpr double kDeg = 180.0 / 3.14159265358979323846;
          if (c.action == protocol::SimAction::kPlace)
            std::snprintf(buf, sizeof buf, "simulator place (%.2f, %.2f) m, yaw %.1f deg", c.x_m,
                          c.y_m, c.yaw_rad * kDeg);
          else if (c.action == protocol::SimAction::kGust)
            std::snprintf(buf, sizeof buf, "simulator gust %.1f m/s towards %.0f deg, %.1f s",
                          c.speed_m_s, c.direction_rad * kDeg, c.duration_s);
          else
            std::snprintf(buf, sizeof buf, "simulator %s", protocol::toString(c.action));
        } else {
          std::snprintf(buf, sizeof buf, "%s",
                        protocol::toString(protocol::Command{0, protocol::CommandBody{c}}.kind()));
        }
      },
      body);
  return buf;
}

}  // namespace pingpose::gs
