#pragma once
// The built-in simulator as the agent's camera and vehicle: quadrotor dynamics with wind,
// and the rendered camera at the frame rate with exposure motion blur, noise and a fixed
// frame latency. Lockstep: each grab() advances simulated time by one frame period, holding
// the last command the vehicle received. Deterministic for a given seed.
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <random>

#include "pingpose/agent/core_config.hpp"
#include "pingpose/agent/interfaces.hpp"
#include "pingpose/agent/sim_config.hpp"
#include "pingpose/sim/quadrotor.hpp"
#include "pingpose/sim/renderer.hpp"

namespace pingpose::agent {

// Truth that belongs to one delivered frame.
struct FrameTruth {
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();  // mid exposure
  sim::RenderTruth render;
};

class SimWorld final : public TruthSource {
 public:
  SimWorld(const AgentCoreConfig& core, const SimSection& sim);

  // Advances one frame period with the held command, renders the frame exposed during its
  // last exposure_s, and delivers the frame from latency_frames periods ago.
  void advanceFrame(CameraFrame* frame);
  void setCommand(const VehicleCommand& c) { command_ = c; }
  // Renders from poses someone else flies (an autopilot's own simulation reporting its pose
  // over MAVLink) instead of the quadrotor: each frame asks pose() for the body pose in W;
  // nullopt (none known yet) keeps the last one. The quadrotor then stands still.
  void followPose(std::function<std::optional<Eigen::Isometry3d>()> pose) {
    follow_ = std::move(pose);
  }
  // An accelerometer-derived world acceleration: truth plus seeded white noise (0.05 m/s^2)
  // and a constant bias (up to 0.03 m/s^2 per axis), as a low-level board reports it.
  Eigen::Vector3d imuAcceleration_world_m_s2();

  const sim::Quadrotor& vehicle() const { return quad_; }
  VehicleTruth vehicleTruth() const override;
  // Truth of the frame last delivered by advanceFrame().
  const FrameTruth& deliveredTruth() const { return delivered_truth_; }
  double time_s() const { return follow_ ? follow_time_s_ : quad_.state().time_s; }
  double framePeriod_s() const { return period_s_; }

  // Test and scenario hooks: cover the pattern with a black card (it is not seen) and
  // set the wind model.
  void setPatternHidden(bool hidden) { pattern_hidden_ = hidden; }
  // Back to the start: on the floor at sim.start_position_world_m / start_yaw_rad, motors
  // off, crash cleared (the reset command). Frames already in the latency queue still arrive.
  void resetVehicle();
  // The same at (x_m, y_m) in W facing yaw_rad, on the floor (the start pose's height).
  void placeVehicle(double x_m, double y_m, double yaw_rad);
  // on: sim.wind as configured; off: still air (WindParams::calm() without the mean wind).
  void setWindOn(bool on);
  bool windOn() const { return wind_on_; }
  // One horizontal gust towards direction_rad in W; false when the wind model has no free
  // gust slot.
  bool gust(double peak_m_s, double direction_rad, double duration_s);
  bool patternHidden() const { return pattern_hidden_; }

 private:
  struct Pending {
    cv::Mat image;
    FrameTruth truth;
    std::uint64_t exposure_time_us = 0;
  };
  void coverPattern(cv::Mat* image, const sim::RenderTruth& truth) const;

  SimSection sim_;
  CameraMount mount_;
  PatternPlacement placement_;
  sim::Quadrotor quad_;
  sim::Renderer renderer_;
  double period_s_;
  VehicleCommand command_;
  std::deque<Pending> queue_;  // frames rendered but not yet delivered; sized latency + 1
  std::vector<Pending> pool_;  // recycled buffers, so no allocation per frame after warm-up
  FrameTruth delivered_truth_;
  cv::Mat delivered_image_;
  std::uint64_t sequence_ = 0;
  bool pattern_hidden_ = false;
  bool wind_on_ = true;
  std::function<std::optional<Eigen::Isometry3d>()> follow_;
  std::optional<Eigen::Isometry3d> followed_;  // the last pose follow_ gave
  double follow_time_s_ = 0;
  std::mt19937_64 imu_rng_;
  Eigen::Vector3d imu_bias_m_s2_ = Eigen::Vector3d::Zero();
};

class SimCamera final : public CameraSource {
 public:
  explicit SimCamera(SimWorld* world) : world_(world) {}
  bool grab(CameraFrame* frame) override {
    world_->advanceFrame(frame);
    return true;
  }
  std::string describe() const override { return "simulator (rendered camera)"; }
  bool pacedByClock() const override { return true; }

 private:
  SimWorld* world_;
};

class SimVehicle final : public VehicleLink {
 public:
  explicit SimVehicle(SimWorld* world) : world_(world) {}
  void send(const VehicleCommand& command, std::uint64_t) override { world_->setCommand(command); }
  std::string describe() const override { return "simulator (quadrotor dynamics)"; }
  std::optional<Eigen::Vector3d> accelerationWorld_m_s2() const override {
    return world_->imuAcceleration_world_m_s2();
  }
  std::string crashReason() const override {
    const auto& s = world_->vehicle().state();
    return s.crashed ? std::string(s.crash_reason) : std::string();
  }
  bool reset() override {
    world_->resetVehicle();
    return true;
  }
  bool place(double x_m, double y_m, double yaw_rad) override {
    world_->placeVehicle(x_m, y_m, yaw_rad);
    return true;
  }
  bool setWind(bool on) override {
    world_->setWindOn(on);
    return true;
  }
  bool gust(double peak_m_s, double direction_rad, double duration_s) override {
    return world_->gust(peak_m_s, direction_rad, duration_s);
  }

 private:
  SimWorld* world_;
};

}  // namespace pingpose::agent
