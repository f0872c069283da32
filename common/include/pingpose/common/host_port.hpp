#pragma once
// The one parser of network addresses as typed by a person or written in a config file:
// the agent's link.listen / --listen, pingpose-ctl's --agent and the ground station's
// address field.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace pingpose {

struct HostPort {
  std::string host;  // without the brackets of "[v6]"
  std::uint16_t port = 0;
  bool operator==(const HostPort&) const = default;
};

struct HostPortOptions {
  // Set: "host", "[v6]" or a bare IPv6 address alone mean this port.
  std::optional<std::uint16_t> default_port = std::nullopt;
  // Port 0 ("pick a free one") makes sense for listening, not for connecting.
  bool allow_port_zero = false;
};

// "host:port" or "[v6]:port". The port is 1 to 5 decimal digits in [0, 65535] (no sign, no
// exponent, no spaces); the host is non-empty and has no spaces. Empty on anything else.
std::optional<HostPort> parseHostPort(std::string_view text, const HostPortOptions& options = {});

// "host:port", or "[v6]:port" when the host holds a ':'; parseHostPort() reads it back.
std::string formatHostPort(const HostPort& address);

}  // namespace pingpose
