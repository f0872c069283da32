#include "pingpose/agent/mavlink_options.hpp"

#include <charconv>

#include "pingpose/common/config_range.hpp"
#include "pingpose/mavlink/codec.hpp"

namespace pingpose::agent {

const char* toString(AutopilotKind kind) {
  switch (kind) {
    case AutopilotKind::kAuto:
      return "auto";
    case AutopilotKind::kPx4:
      return "px4";
    case AutopilotKind::kArduPilot:
      return "ardupilot";
  }
  return "?";
}

const char* toString(MavlinkControl control) {
  return control == MavlinkControl::kAttitude ? "attitude" : "position";
}

std::optional<MavlinkUrl> parseMavlinkUrl(const std::string& url, std::string* error) {
  auto fail = [&](std::string why) -> std::optional<MavlinkUrl> {
    *error = std::move(why);
    return std::nullopt;
  };
  MavlinkUrl u;
  const auto starts = [&](const char* p) { return url.rfind(p, 0) == 0; };
  if (starts("serial:")) {
    // serial:DEVICE:BAUD; the device itself may not hold ':'.
    const std::string rest = url.substr(7);
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos || colon == 0)
      return fail("expected serial:DEVICE:BAUD (serial:/dev/ttyACM0:921600), not '" + url + "'");
    u.kind = MavlinkUrl::Kind::kSerial;
    u.device = rest.substr(0, colon);
    const std::string baud = rest.substr(colon + 1);
    const auto [end, ec] = std::from_chars(baud.data(), baud.data() + baud.size(), u.baud);
    if (ec != std::errc() || end != baud.data() + baud.size() || u.baud < 1200 || u.baud > 12000000)
      return fail("the baud rate '" + baud + "' is not a number in 1200..12000000");
    return u;
  }
  const bool listen = starts("udp-listen:");
  if (!listen && !starts("udp:"))
    return fail("expected serial:DEVICE:BAUD, udp-listen:HOST:PORT or udp:HOST:PORT, not '" + url +
                "'");
  const std::string addr = url.substr(listen ? 11 : 4);
  const auto hp = parseHostPort(addr, {.allow_port_zero = listen});
  if (!hp)
    return fail("expected HOST:PORT after '" + url.substr(0, listen ? 11 : 4) + "', not '" + addr +
                "'");
  u.kind = listen ? MavlinkUrl::Kind::kUdpListen : MavlinkUrl::Kind::kUdp;
  u.address = *hp;
  return u;
}

std::optional<std::string> MavlinkOptions::validate() const {
  if (auto e = checkRanges(*this)) return e;
  std::string error;
  if (!parseMavlinkUrl(url, &error)) return "url: " + error;
  if (!signing_key.empty() && !mavlink::parseSigningKeyHex(signing_key))
    return "signing_key: expected 64 hex characters (a 32-byte key), or empty for unsigned";
  return std::nullopt;
}

}  // namespace pingpose::agent
