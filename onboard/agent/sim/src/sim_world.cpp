#include "pingpose/agent/sim_world.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace pingpose::agent {

SimWorld::SimWorld(const AgentCoreConfig& core, const SimSection& sim)
    : sim_(sim),
      mount_(core.estimator.mount),
      placement_(core.estimator.placement),
      quad_(sim.vehicle, sim.wind, sim.seed),
      renderer_(core.camera_model, core.pattern, sim.render),
      period_s_(1.0 / core.camera.rate_hz) {
  quad_.reset(sim.start_position_world_m, sim.start_yaw_rad);
  imu_rng_.seed(sim.seed ^ 0xA5A5A5A5ULL);
  std::uniform_real_distribution<double> bias(-0.03, 0.03);
  // One draw per statement: the order of function arguments is unspecified (GCC draws them
  // last to first on x86-64, first to last on aarch64). z, y, x, as the x86-64 build has.
  const double bz = bias(imu_rng_), by = bias(imu_rng_), bx = bias(imu_rng_);
  imu_bias_m_s2_ = Eigen::Vector3d(bx, by, bz);
}

void SimWorld::resetVehicle() {
  quad_.reset(sim_.start_position_world_m, sim_.start_yaw_rad, quad_.state().time_s);
  command_ = VehicleCommand{};
}

void SimWorld::placeVehicle(double x_m, double y_m, double yaw_rad) {
  quad_.reset(Eigen::Vector3d(x_m, y_m, sim_.start_position_world_m.z()), yaw_rad,
              quad_.state().time_s);
  command_ = VehicleCommand{};
}

void SimWorld::setWindOn(bool on) {
  sim::WindParams still = sim::WindParams::calm();
  still.mean_world_m_s.setZero();
  quad_.wind().setParams(on ? sim_.wind : still);
  wind_on_ = on;
}

bool SimWorld::gust(double peak_m_s, double direction_rad, double duration_s) {
  return quad_.wind().startGust(
      Eigen::Vector3d(std::cos(direction_rad), std::sin(direction_rad), 0.0), peak_m_s, duration_s);
}

Eigen::Vector3d SimWorld::imuAcceleration_world_m_s2() {
  std::normal_distribution<double> noise(0.0, 0.05);
  // z, y, x: see the bias in the constructor.
  const double nz = noise(imu_rng_), ny = noise(imu_rng_), nx = noise(imu_rng_);
  return quad_.state().acceleration_world_m_s2 + imu_bias_m_s2_ + Eigen::Vector3d(nx, ny, nz);
}

void SimWorld::coverPattern(cv::Mat* image, const sim::RenderTruth& truth) const {
  // A black card held in front of the board: everything within the balls' image hull
  // (plus a margin) goes to the board's dark level.
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (int m = 0; m < 4; ++m) {
    if (!std::isfinite(truth.marker_px[m].x())) continue;
    const double r = truth.marker_radius_px[m] * 2.0 + 4.0;
    x0 = std::min(x0, truth.marker_px[m].x() - r);
    x1 = std::max(x1, truth.marker_px[m].x() + r);
    y0 = std::min(y0, truth.marker_px[m].y() - r);
    y1 = std::max(y1, truth.marker_px[m].y() + r);
  }
  if (x1 < x0) return;
  const cv::Rect box(cv::Point(static_cast<int>(std::floor(x0)), static_cast<int>(std::floor(y0))),
                     cv::Point(static_cast<int>(std::ceil(x1)), static_cast<int>(std::ceil(y1))));
  const cv::Rect clipped = box & cv::Rect(0, 0, image->cols, image->rows);
  if (clipped.area() > 0) (*image)(clipped).setTo(cv::Scalar::all(8));
}

void SimWorld::advanceFrame(CameraFrame* frame) {
  const double exposure = sim_.exposure_s;
  Eigen::Isometry3d T_open, T_close;
  double t_mid_s = 0;
  if (follow_) {
    if (auto p = follow_()) followed_ = *p;
    T_open = T_close = followed_.value_or(quad_.state().T_world_body());
    follow_time_s_ += period_s_;
    t_mid_s = follow_time_s_ - 0.5 * exposure;
  } else {
    // Step to shutter open, then through the exposure, with the held command.
    if (period_s_ - exposure > 0) quad_.step(command_, period_s_ - exposure);
    T_open = quad_.state().T_world_body();
    if (exposure > 0) quad_.step(command_, exposure);
    T_close = quad_.state().T_world_body();
    t_mid_s = quad_.state().time_s - 0.5 * exposure;
  }

  Pending p;
  if (!pool_.empty()) {
    p = std::move(pool_.back());
    pool_.pop_back();
  }
  const CameraMount& mount = mount_;
  const PatternPlacement& placement = placement_;
  renderer_.render(sim::cameraFromVehicle(T_open, mount, placement),
                   sim::cameraFromVehicle(T_close, mount, placement),
                   sim_.seed * 0x9E3779B97F4A7C15ULL + sequence_, &p.image, &p.truth.render);
  Eigen::Isometry3d T_mid = T_open;
  T_mid.translation() = 0.5 * (T_open.translation() + T_close.translation());
  T_mid.linear() = Eigen::Quaterniond(T_open.linear())
                       .slerp(0.5, Eigen::Quaterniond(T_close.linear()))
                       .toRotationMatrix();
  p.truth.T_world_body = T_mid;
  if (pattern_hidden_) coverPattern(&p.image, p.truth.render);
  p.exposure_time_us = static_cast<std::uint64_t>(std::llround(t_mid_s * 1e6));
  queue_.push_back(std::move(p));

  // Deliver the oldest frame once latency_frames newer ones exist (before that, the first
  // frame is delivered repeatedly: the camera's pipeline filling up).
  Pending& front = queue_.front();
  std::swap(delivered_image_, front.image);
  delivered_truth_ = front.truth;
  frame->exposure_time_us = front.exposure_time_us;
  if (static_cast<int>(queue_.size()) > sim_.latency_frames) {
    pool_.push_back(std::move(queue_.front()));
    queue_.pop_front();
  } else {
    // Keep a copy in the queue for the next delivery.
    delivered_image_.copyTo(front.image);
  }
  frame->image = delivered_image_;
  frame->format = sim_.render.format;
  frame->sequence = sequence_++;
}

VehicleTruth SimWorld::vehicleTruth() const {
  if (follow_ && followed_)
    return {followed_->translation(), Eigen::Quaterniond(followed_->linear())};
  const auto& st = quad_.state();
  return {st.position_world_m, st.q_world_body};
}

}  // namespace pingpose::agent
