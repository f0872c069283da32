#pragma once
// Builds the agent's parts from the configuration (camera source, vehicle link, clock,
// simulator) and paces the loop: lockstep or real time.
#include <memory>

#include "pingpose/agent/agent.hpp"
#include "pingpose/agent/config.hpp"
#include "pingpose/agent/sim_autopilot.hpp"
#include "pingpose/agent/sim_world.hpp"
#include "pingpose/common/result.hpp"

namespace pingpose::agent {

class AgentRuntime {
 public:
  // Fails with a message when a camera source cannot be opened.
  static Result<std::unique_ptr<AgentRuntime>> create(const AgentConfig& config);

  // Waits for the next tick (real time: sleeps to the frame time; lockstep: no wait) and
  // runs it. false when the camera ended.
  bool step(bool link_alive = true);

  Agent& agent() { return *agent_; }
  SimWorld* sim() { return sim_.get(); }  // null unless simulating
  // The simulated autopilot (sim.autopilot.type with vehicle.type mavlink); else null.
  SimAutopilot* simAutopilot() { return sim_autopilot_.get(); }
  VehicleLink& vehicle() { return *vehicle_; }
  Clock& clock() { return *clock_; }
  const AgentConfig& config() const { return config_; }
  std::string describe() const;

 private:
  explicit AgentRuntime(const AgentConfig& config) : config_(config) {}
  AgentConfig config_;
  std::unique_ptr<Clock> clock_;
  std::unique_ptr<SimWorld> sim_;
  std::unique_ptr<CameraSource> camera_;
  std::unique_ptr<VehicleLink> vehicle_;
  std::unique_ptr<SimAutopilot> sim_autopilot_;
  std::unique_ptr<Agent> agent_;
  std::uint64_t next_tick_us_ = 0;
  std::uint64_t ticks_ = 0;
};

}  // namespace pingpose::agent
