#pragma once
// "HOST:PORT" parsing for the agent address (the same rules as pingpose-ctl's --agent).
#include <cstdint>
#include <optional>
#include <string>

namespace pingpose::gs {

struct HostPort {
  std::string host;
  std::uint16_t port = 0;
};

// "host:port", "[v6]:port" (brackets stripped) or "host" alone (default_port). Empty on a
// missing host, a port that is not an integer in [1, 65535], or trailing garbage.
std::optional<HostPort> parseHostPort(const std::string& text, std::uint16_t default_port);
std::string formatHostPort(const HostPort& address);

}  // namespace pingpose::gs
