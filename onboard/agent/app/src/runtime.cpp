#include "pingpose/agent/runtime.hpp"

#include "pingpose/agent/camera_sources.hpp"
#include "pingpose/agent/mavlink_vehicle.hpp"
#include "pingpose/agent/null_vehicle.hpp"
#include "pingpose/agent/threaded_camera.hpp"
#include "pingpose/common/ned.hpp"

namespace pingpose::agent {

Result<std::unique_ptr<AgentRuntime>> AgentRuntime::create(const AgentConfig& config) {
  using R = Result<std::unique_ptr<AgentRuntime>>;
  std::unique_ptr<AgentRuntime> rt(new AgentRuntime(config));
  RealtimeClock* realtime = nullptr;
  if (config.clock == ClockMode::kRealtime) {
    auto clock = std::make_unique<RealtimeClock>(config.camera.spin_wait_us);
    realtime = clock.get();
    rt->clock_ = std::move(clock);
  } else {
    rt->clock_ = std::make_unique<LockstepClock>();
  }
  if (config.camera.source == "sim") {
    rt->sim_ = std::make_unique<SimWorld>(config, config.sim);
    rt->camera_ = std::make_unique<SimCamera>(rt->sim_.get());
  } else {
    auto camera = makeCameraSource(config.camera, rt->clock_.get());
    if (!camera) return R::failure(camera.error());
    rt->camera_ = std::move(camera).value();
    // A live camera is read on its own thread: a stall costs the loop at most
    // kStallTimeoutFrames periods per tick, and is counted.
    if (!rt->camera_->pacedByClock())
      rt->camera_ = std::make_unique<ThreadedCamera>(std::move(rt->camera_), config.camera.rate_hz,
                                                     kStallTimeoutFrames / config.camera.rate_hz);
  }
  if (config.vehicle == "sim" && rt->sim_) {
    rt->vehicle_ = std::make_unique<SimVehicle>(rt->sim_.get());
  } else if (config.vehicle == "mavlink") {
    auto link = MavlinkVehicle::open(config.mavlink, config.control.mass_kg);
    if (!link) return R::failure(link.error());
    const std::uint16_t port = link.value()->transport().localPort();
    MavlinkVehicle* mav = link.value().get();
    rt->vehicle_ = std::move(link).value();
    if (rt->sim_ && config.sim.autopilot.type == "none") {
      // An autopilot that simulates itself (PX4 SITL, the emulator): the rendered camera
      // follows the pose it reports, its local origin at the simulator's start position and
      // its north at sim.autopilot.heading_offset_rad in W.
      const Eigen::Vector3d origin = config.sim.start_position_world_m;
      const Eigen::Matrix3d R_world_ned =
          worldFromNedWithNorthAt(config.sim.autopilot.heading_offset_rad);
      rt->sim_->followPose([mav, origin, R_world_ned]() -> std::optional<Eigen::Isometry3d> {
        const auto T_ned = mav->reportedPoseNed();
        if (!T_ned) return std::nullopt;
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.translation() = origin + R_world_ned * T_ned->translation();
        T.linear() = R_world_ned * T_ned->linear() * flipYZ();
        return T;
      });
    }
    if (rt->sim_ && config.sim.autopilot.type != "none") {
      if (port == 0)
        return R::failure(
            "sim.autopilot: the simulated autopilot needs vehicle.mavlink.url "
            "udp-listen:HOST:PORT");
      SimAutopilotOptions o;
      o.kind = config.sim.autopilot.type == "ardupilot" ? AutopilotKind::kArduPilot
                                                        : AutopilotKind::kPx4;
      o.system_id = config.mavlink.target_system ? config.mavlink.target_system : 1;
      o.component_id = config.mavlink.target_component ? config.mavlink.target_component : 1;
      o.hover_thrust = config.sim.autopilot.hover_thrust;
      o.heading_offset_rad = config.sim.autopilot.heading_offset_rad;
      o.signing_key = config.mavlink.signing_key;
      o.refuse_arm_reason = config.sim.autopilot.refuse_arm_reason;
      auto ap = SimAutopilot::open(rt->sim_.get(), o, port);
      if (!ap) return R::failure(ap.error());
      rt->sim_autopilot_ = std::move(ap).value();
    }
  } else {
    rt->vehicle_ = std::make_unique<NullVehicle>();
  }
  rt->agent_ =
      std::make_unique<Agent>(config, rt->camera_.get(), rt->vehicle_.get(), rt->clock_.get());
  // The parts hold the clock but have not read it; frame 0 is due now, not at construction.
  if (realtime) realtime->restart();
  return R(std::move(rt));
}

bool AgentRuntime::step(bool link_alive) {
  // Live cameras pace themselves (grab blocks); the simulator and recorded images are paced
  // by the clock and run on their own time base.
  if (camera_->pacedByClock()) {
    next_tick_us_ = frameTimeUs(ticks_, config_.camera.rate_hz);
    clock_->waitUntilUs(next_tick_us_);
    ++ticks_;
    const bool ok = agent_->tick(link_alive, next_tick_us_);
    if (sim_autopilot_) sim_autopilot_->pump();
    return ok;
  }
  ++ticks_;
  return agent_->tick(link_alive);
}

std::string AgentRuntime::describe() const {
  return "camera: " + camera_->describe() + "; vehicle: " + vehicle_->describe() +
         "; clock: " + (clock_->realtime() ? "real time" : "lockstep");
}

}  // namespace pingpose::agent
