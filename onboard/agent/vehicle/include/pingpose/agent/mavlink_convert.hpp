#pragma once
// Conversions at the edge of MAVLink shared by the vehicle link and the simulated autopilot:
// its quaternion arrays, its fixed-size texts, and the wall clock its signing rules need.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>

#include "pingpose/mavlink/messages.hpp"

namespace pingpose::agent {

// MAVLink's [w, x, y, z]; a (near) zero quaternion, as a sender without one fills in, is the
// identity.
Eigen::Quaterniond quatFromMavlink(const std::array<float, 4>& q);
std::array<float, 4> quatToMavlink(const Eigen::Quaterniond& q);

// STATUSTEXT's text up to its first NUL (all 50 characters when there is none), and the
// message with text cut to fit.
std::string statusText(const mavlink::Statustext& s);
mavlink::Statustext makeStatustext(std::uint8_t severity, const std::string& text);

// Microseconds since 1970 (UTC), for the signing timestamps.
std::uint64_t unixTimeUs();

}  // namespace pingpose::agent
