#include "pingpose/gs/address.hpp"

#include <cctype>

namespace pingpose::gs {

std::optional<HostPort> parseHostPort(const std::string& text, std::uint16_t default_port) {
  std::string s = text;
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(0, 1);
  if (s.empty()) return std::nullopt;
  HostPort out;
  std::string port_text;
  if (s.front() == '[') {
    const auto close = s.find(']');
    if (close == std::string::npos || close == 1) return std::nullopt;
    out.host = s.substr(1, close - 1);
    const std::string rest = s.substr(close + 1);
    if (!rest.empty()) {
      if (rest[0] != ':') return std::nullopt;
      port_text = rest.substr(1);
      if (port_text.empty()) return std::nullopt;
    }
  } else {
    const auto colon = s.rfind(':');
    if (colon != std::string::npos && s.find(':') != colon) {
      out.host = s;  // a bare IPv6 address without a port
    } else if (colon != std::string::npos) {
      out.host = s.substr(0, colon);
      port_text = s.substr(colon + 1);
      if (port_text.empty()) return std::nullopt;
    } else {
      out.host = s;
    }
  }
  if (out.host.empty()) return std::nullopt;
  if (port_text.empty()) {
    out.port = default_port;
    return out;
  }
  unsigned long value = 0;
  for (const char c : port_text) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
    value = value * 10 + static_cast<unsigned long>(c - '0');
    if (value > 65535) return std::nullopt;
  }
  if (value == 0) return std::nullopt;
  out.port = static_cast<std::uint16_t>(value);
  return out;
}

std::string formatHostPort(const HostPort& address) {
  if (address.host.find(':') != std::string::npos)
    return "[" + address.host + "]:" + std::to_string(address.port);
  return address.host + ":" + std::to_string(address.port);
}

}  // namespace pingpose::gs
