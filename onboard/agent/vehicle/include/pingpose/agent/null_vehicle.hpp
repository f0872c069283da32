#pragma once
// Vehicle links other than the simulator's (which lives with the simulator, sim_world.hpp).
#include <string>

#include "pingpose/agent/interfaces.hpp"

namespace pingpose::agent {

// No vehicle: estimate only. Commands go nowhere.
class NullVehicle final : public VehicleLink {
 public:
  void send(const VehicleCommand&, std::uint64_t) override {}
  std::string describe() const override { return "none (estimate only)"; }
};

}  // namespace pingpose::agent
