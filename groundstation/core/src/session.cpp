#include "pingpose/gs/session.hpp"

#include <type_traits>

namespace pingpose::gs {

const char* toString(LinkStatus::State state) {
  switch (state) {
    case LinkStatus::State::kDisconnected:
      return "disconnected";
    case LinkStatus::State::kConnecting:
      return "connecting";
    case LinkStatus::State::kConnected:
      return "connected";
    case LinkStatus::State::kLost:
      return "LINK LOST";
  }
  return "?";
}

void ItemQueue::push(TelemetryItem item) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (std::holds_alternative<protocol::StateMessage>(item)) {
    if (queued_states_ >= max_states_) {
      for (auto it = items_.begin(); it != items_.end(); ++it) {
        if (std::holds_alternative<protocol::StateMessage>(*it)) {
          items_.erase(it);
          --queued_states_;
          ++dropped_states_;
          break;
        }
      }
    }
    ++queued_states_;
  }
  items_.push_back(std::move(item));
}

void ItemQueue::drainInto(std::vector<TelemetryItem>& out) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& item : items_) out.push_back(std::move(item));
  items_.clear();
  queued_states_ = 0;
}

std::uint64_t ItemQueue::droppedStates() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_states_;
}

std::size_t ItemQueue::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return items_.size();
}

std::optional<std::string> GroundSessionConfig::validate() const {
  if (auto e = store.validate()) return e;
  if (max_events == 0) return "session.max_events: must be >= 1";
  return std::nullopt;
}

GroundSession::GroundSession(GroundSessionConfig config) : config_(config), store_(config.store) {}

void GroundSession::logLocal(protocol::Severity severity, const std::string& text) {
  protocol::Event e;
  e.time_us = store_.latest() ? store_.latest()->time_us : 0;
  e.severity = severity;
  e.text = text;
  events_.push_back({std::move(e), true});
  if (events_.size() > config_.max_events) events_.pop_front();
  ++events_version_;
}

void GroundSession::ingest(const TelemetryItem& item) {
  std::visit(
      [this](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, protocol::StateMessage>) {
          const std::uint64_t restarts = store_.restarts();
          store_.add(v);
          if (store_.restarts() != restarts) {
            recent_.clear();
            forgetAutopilot();
            logLocal(protocol::Severity::kWarning,
                     "agent clock went back: agent restarted, plots cleared");
          }
          recent_.push_back(v);
          if (recent_.size() > config_.recent_states) recent_.pop_front();
        } else if constexpr (std::is_same_v<T, protocol::Event>) {
          events_.push_back({v, false, v.text.rfind(kVehicleEventPrefix, 0) == 0});
          if (events_.size() > config_.max_events) events_.pop_front();
          if (v.text.rfind("gains ", 0) == 0) {
            gain_changes_.push_back(v);
            if (gain_changes_.size() > config_.max_events) gain_changes_.pop_front();
          }
          ++events_version_;
        } else if constexpr (std::is_same_v<T, protocol::AutopilotStatus>) {
          autopilot_ = v;
          store_.setAutopilot(v);
          ++autopilot_version_;
        } else if constexpr (std::is_same_v<T, protocol::Thumbnail>) {
          thumbnail_ = v;
          ++thumbnail_version_;
        } else if constexpr (std::is_same_v<T, protocol::ConfigText>) {
          config_text_ = v;
          ++config_version_;
        } else if constexpr (std::is_same_v<T, SchemaText>) {
          const bool was_complete = schema_pages_.complete();
          if (auto e = schema_pages_.add(v.yaml))
            logLocal(protocol::Severity::kWarning, *e);
          else if (!was_complete && schema_pages_.complete())
            ++schema_version_;
        } else if constexpr (std::is_same_v<T, CommandUpdate>) {
          commands_.apply(v);
          if (v.phase == CommandUpdate::Phase::kSent) {
            command_marks_.push_back(
                {store_.empty() ? 0.0 : store_.lastTime(), v.ticket, v.description});
            if (command_marks_.size() > config_.max_events) command_marks_.pop_front();
          }
          if (v.phase == CommandUpdate::Phase::kAck &&
              v.ack.status == protocol::AckStatus::kRejected) {
            const CommandRecord* r = commands_.find(v.ticket);
            logLocal(protocol::Severity::kWarning,
                     (r ? r->description : std::string(protocol::toString(v.kind))) +
                         " rejected: " + v.ack.reason);
          } else if (v.phase == CommandUpdate::Phase::kTimedOut) {
            logLocal(protocol::Severity::kError,
                     std::string(protocol::toString(v.kind)) + ": no acknowledgement");
          }
        } else if constexpr (std::is_same_v<T, LinkStatus>) {
          if (v.state != link_.state) {
            if (v.state == LinkStatus::State::kLost)
              logLocal(protocol::Severity::kError, "link lost: no datagram from the agent");
            else if (v.state == LinkStatus::State::kConnected)
              logLocal(protocol::Severity::kInfo, "link up");
            else if (v.state == LinkStatus::State::kDisconnected)
              logLocal(protocol::Severity::kInfo, "disconnected");
          }
          // Why the link does not come up (a wrong key, stamps, nothing listening), once per
          // change; a lost link is said above.
          using D = protocol::AgentLinkStatus;
          if (v.diagnosis != link_.diagnosis && v.diagnosis != D::kConnecting &&
              v.diagnosis != D::kConnected && v.diagnosis != D::kLost &&
              v.state != LinkStatus::State::kDisconnected)
            logLocal(protocol::Severity::kError, v.diagnosis_text);
          if (v.session_id && link_.session_id && *v.session_id != *link_.session_id) {
            schema_pages_.clear();  // another run, maybe another build
            logLocal(protocol::Severity::kWarning, "the agent restarted (new session)");
            forgetAutopilot();
          }
          link_ = v;
        }
      },
      item);
}

const protocol::StateMessage* GroundSession::stateNear(std::uint64_t time_us) const {
  const protocol::StateMessage* best = nullptr;
  std::uint64_t best_d = ~std::uint64_t{0};
  for (const auto& s : recent_) {
    const std::uint64_t d = s.time_us > time_us ? s.time_us - time_us : time_us - s.time_us;
    if (d < best_d) {
      best_d = d;
      best = &s;
    }
  }
  return best;
}

void GroundSession::forgetAutopilot() {
  if (!autopilot_) return;
  autopilot_.reset();
  ++autopilot_version_;
}

std::optional<double> GroundSession::autopilotAgeS() const {
  if (!autopilot_ || !store_.latest()) return std::nullopt;
  const std::uint64_t state_us = store_.latest()->time_us;
  if (state_us <= autopilot_->time_us) return 0.0;
  return static_cast<double>(state_us - autopilot_->time_us) * 1e-6;
}

std::optional<protocol::FlightState> GroundSession::flightState() const {
  if (store_.latest()) return store_.latest()->flight_state;
  return link_.agent_flight_state;
}

}  // namespace pingpose::gs
