#include "pingpose/common/host_port.hpp"

namespace pingpose {

namespace {

std::optional<std::uint16_t> parsePort(std::string_view s, bool allow_zero) {
  if (s.empty() || s.size() > 5) return std::nullopt;
  unsigned value = 0;
  for (const char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    value = value * 10 + static_cast<unsigned>(c - '0');
  }
  if (value > 65535 || (value == 0 && !allow_zero)) return std::nullopt;
  return static_cast<std::uint16_t>(value);
}

bool validHost(std::string_view h) {
  if (h.empty()) return false;
  for (const char c : h)
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '[' || c == ']' || c == '/')
      return false;
  return true;
}

}  // namespace

std::optional<HostPort> parseHostPort(std::string_view s, const HostPortOptions& options) {
  std::string_view host;
  std::optional<std::string_view> port;
  if (!s.empty() && s.front() == '[') {
    const auto close = s.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    host = s.substr(1, close - 1);
    const std::string_view rest = s.substr(close + 1);
    if (!rest.empty()) {
      if (rest.front() != ':') return std::nullopt;
      port = rest.substr(1);
    }
  } else {
    const auto colon = s.rfind(':');
    if (colon == std::string_view::npos) {
      host = s;
    } else if (s.find(':') != colon) {
      host = s;  // a bare IPv6 address: a port needs the brackets
    } else {
      host = s.substr(0, colon);
      port = s.substr(colon + 1);
    }
  }
  if (!validHost(host)) return std::nullopt;
  HostPort out{std::string(host), 0};
  if (!port) {
    if (!options.default_port) return std::nullopt;
    out.port = *options.default_port;
    return out;
  }
  const auto p = parsePort(*port, options.allow_port_zero);
  if (!p) return std::nullopt;
  out.port = *p;
  return out;
}

std::string formatHostPort(const HostPort& address) {
  if (address.host.find(':') != std::string::npos)
    return "[" + address.host + "]:" + std::to_string(address.port);
  return address.host + ":" + std::to_string(address.port);
}

}  // namespace pingpose
