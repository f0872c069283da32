#include "pingpose/gs/address.hpp"

#include <cctype>

namespace pingpose::gs {

std::optional<HostPort> parseHostPort(const std::string& text, std::uint16_t default_port) {
  std::string s = text;
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(0, 1);
  return pingpose::parseHostPort(s, {.default_port = default_port});
}

}  // namespace pingpose::gs
