#pragma once
// The paper's four control loops, one enum for the controller and the wire (the values are
// the protocol's axis byte, protocol/PROTOCOL.md).
#include <cstdint>

namespace pingpose {

// The roll loop controls lateral y, pitch forward x (both in the yaw-aligned frame), yaw the
// heading, thrust the height z.
enum class Axis : std::uint8_t { kRoll = 0, kPitch = 1, kYaw = 2, kThrust = 3 };
inline constexpr int kAxisCount = 4;

}  // namespace pingpose
