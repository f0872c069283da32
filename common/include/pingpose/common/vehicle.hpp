#pragma once
// Types shared by the controller, the simulator and the vehicle link: what the onboard
// computer sends to the AscTec low-level board (the paper's interface).

namespace pingpose {

// What the AscTec low-level board takes. Angles in the body's yaw-aligned sense (ZYX Euler:
// R = Rz(yaw) Ry(pitch) Rx(roll), body FLU). With FLU, a positive pitch tilts the nose down
// and accelerates the vehicle forward (+x of the yaw-aligned frame); a positive roll tilts
// the left side up and accelerates the vehicle to the right (-y of the yaw-aligned frame).
// yaw_rate_rad_s is about world +Z (counter-clockwise seen from above). thrust_n is the
// collective thrust of all four rotors along body +z, newtons. With motors_on false the
// low-level board stops the motors whatever the other fields say.
struct VehicleCommand {
  double roll_rad = 0, pitch_rad = 0, yaw_rate_rad_s = 0, thrust_n = 0;
  bool motors_on = false;
};

}  // namespace pingpose
