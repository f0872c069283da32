#pragma once
// When the ground station fetches the agent's configuration (get_config) again, so that the
// gains, the rig and the visibility envelope it shows are the agent's: at every
// (re)connection, when the agent's session id changes (the agent restarted) and when its
// configuration version changes (gains, colour thresholds or thumbnails changed, by this or
// another ground station or by pingpose-ctl). Fed by what the window already has (the link
// status items and the command tracker), so it is tested without a network.
#include <cstdint>
#include <optional>
#include <string>

#include "pingpose/gs/command_tracker.hpp"
#include "pingpose/gs/parameters.hpp"
#include "pingpose/gs/telemetry.hpp"

namespace pingpose::gs {

class ConfigSync {
 public:
  // Call every frame. The reason to send get_config now ("connected", "the agent restarted",
  // "configuration version 3 -> 4"), else nullopt. Nothing is asked while a fetch is
  // unanswered; one that got no answer is asked again.
  std::optional<std::string> due(const LinkStatus& link, const CommandTracker& commands);
  // The get_config sent for what due() returned (ticket 0: it could not be sent; asked again).
  void sent(std::uint64_t ticket);
  // The get_schema page to ask for now: the first of pages still missing, one at a time,
  // asked again when unanswered; nothing after a refusal (an agent without a schema) until
  // the agent's session changes.
  std::optional<std::uint16_t> schemaDue(const LinkStatus& link, const CommandTracker& commands,
                                         const SchemaPages& pages);
  void schemaSent(std::uint64_t ticket);
  // A new link (Connect): the next connection fetches.
  void reset() { *this = ConfigSync{}; }

 private:
  void want(std::string reason);

  bool was_connected_ = false;
  bool need_ = false;
  std::string reason_;
  std::optional<std::uint64_t> session_;
  std::optional<std::uint32_t> version_;
  std::uint64_t ticket_ = 0;  // the get_config in flight
  std::optional<std::uint64_t> schema_refused_session_;
  std::optional<std::uint64_t> schema_asked_session_;
  std::uint64_t schema_ticket_ = 0;
};

}  // namespace pingpose::gs
