#include "pingpose/gs/config_sync.hpp"

namespace pingpose::gs {

void ConfigSync::want(std::string reason) {
  if (!need_) reason_ = std::move(reason);
  need_ = true;
}

std::optional<std::string> ConfigSync::due(const LinkStatus& link, const CommandTracker& commands) {
  if (link.state != LinkStatus::State::kConnected) {
    was_connected_ = false;
    return std::nullopt;
  }
  if (!was_connected_) {
    was_connected_ = true;
    want("connected");
  }
  if (link.session_id) {
    if (session_ && *session_ != *link.session_id) {
      want("the agent restarted");
      version_.reset();  // a new run counts its versions afresh
    }
    session_ = link.session_id;
  }
  if (link.config_version) {
    if (version_ && *version_ != *link.config_version)
      want("configuration version " + std::to_string(*version_) + " -> " +
           std::to_string(*link.config_version));
    version_ = link.config_version;
  }
  if (ticket_ != 0) {
    const CommandRecord* r = commands.find(ticket_);
    if (r && !isFinal(r->phase)) return std::nullopt;  // still waiting for its answer
    if (r && r->phase == CommandPhase::kTimedOut) want("no answer to get_config");
    ticket_ = 0;
  }
  if (!need_) return std::nullopt;
  return reason_;
}

std::optional<std::uint16_t> ConfigSync::schemaDue(const LinkStatus& link,
                                                   const CommandTracker& commands,
                                                   const SchemaPages& pages) {
  if (link.state != LinkStatus::State::kConnected || !link.session_id) return std::nullopt;
  if (schema_ticket_ != 0) {
    const CommandRecord* r = commands.find(schema_ticket_);
    if (r && !isFinal(r->phase)) return std::nullopt;
    if (r && r->phase == CommandPhase::kRejected) schema_refused_session_ = schema_asked_session_;
    schema_ticket_ = 0;
  }
  if (schema_refused_session_ == link.session_id) return std::nullopt;
  const auto page = pages.missing();
  if (page) schema_asked_session_ = link.session_id;
  return page;
}

void ConfigSync::schemaSent(std::uint64_t ticket) {
  schema_ticket_ = ticket;
}

void ConfigSync::sent(std::uint64_t ticket) {
  if (ticket == 0) return;
  ticket_ = ticket;
  need_ = false;
}

}  // namespace pingpose::gs
