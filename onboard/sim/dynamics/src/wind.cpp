#include "pingpose/sim/wind.hpp"
#include "pingpose/sim/dynamics_fields.hpp"

#include <cassert>
#include <cmath>

namespace pingpose::sim {

namespace {
constexpr double kTwoPi = 6.28318530717958647692;
}

std::optional<std::string> WindParams::validate() const {
  if (auto e = checkRanges(*this)) return e;
  if (!(gust_max_duration_s >= gust_min_duration_s))
    return std::string("gust_max_duration_s: must be >= gust_min_duration_s");
  return std::nullopt;
}

WindParams WindParams::calm() {
  WindParams p;
  p.turbulence_sigma_m_s.setZero();
  p.gust_rate_hz = 0;
  return p;
}

Wind::Wind(WindParams params, uint64_t seed) : params_(std::move(params)), rng_(seed) {
  assert(!params_.validate());
  for (int k = 0; k < 3; ++k)
    turbulence_world_m_s_[k] = params_.turbulence_sigma_m_s[k] * normal_(rng_);
  updateVelocity();
}

void Wind::step(double dt_s) {
  if (!(dt_s > 0) || !std::isfinite(dt_s)) return;
  const double a = std::exp(-dt_s / params_.turbulence_tau_s);
  const double b = std::sqrt(1.0 - a * a);
  // Always draw three normals and one uniform per step so the random sequence does not
  // depend on the parameters' values (only on the step calls).
  for (int k = 0; k < 3; ++k) {
    const double n = normal_(rng_);
    turbulence_world_m_s_[k] =
        a * turbulence_world_m_s_[k] + b * params_.turbulence_sigma_m_s[k] * n;
  }
  time_s_ += dt_s;

  const double u_start = uniform_(rng_);
  const double p_start = 1.0 - std::exp(-params_.gust_rate_hz * dt_s);
  if (u_start < p_start) {
    for (Gust& g : gusts_) {
      if (g.active) continue;
      g.active = true;
      g.start_s = time_s_;
      g.peak_m_s = params_.gust_max_m_s * uniform_(rng_);
      g.duration_s = params_.gust_min_duration_s +
                     (params_.gust_max_duration_s - params_.gust_min_duration_s) * uniform_(rng_);
      const double azimuth = kTwoPi * uniform_(rng_);
      const double z = params_.gust_horizontal_only ? 0.0 : 2.0 * uniform_(rng_) - 1.0;
      const double r = std::sqrt(1.0 - z * z);
      g.direction_world = Eigen::Vector3d(r * std::cos(azimuth), r * std::sin(azimuth), z);
      break;
    }
  }
  updateVelocity();
}

void Wind::setParams(const WindParams& params) {
  assert(!params.validate());
  params_ = params;
  for (int k = 0; k < 3; ++k)
    if (params_.turbulence_sigma_m_s[k] == 0) turbulence_world_m_s_[k] = 0;
  if (params_.gust_rate_hz == 0 && params_.turbulence_sigma_m_s.isZero())
    for (Gust& g : gusts_) g.active = false;
  updateVelocity();
}

bool Wind::startGust(const Eigen::Vector3d& direction_world, double peak_m_s, double duration_s) {
  if (!(peak_m_s > 0) || !(duration_s > 0) || !(direction_world.norm() > 0)) return false;
  for (Gust& g : gusts_) {
    if (g.active) continue;
    g.active = true;
    g.start_s = time_s_;
    g.peak_m_s = peak_m_s;
    g.duration_s = duration_s;
    g.direction_world = direction_world.normalized();
    updateVelocity();
    return true;
  }
  return false;
}

void Wind::updateVelocity() {
  Eigen::Vector3d v = params_.mean_world_m_s + turbulence_world_m_s_;
  for (Gust& g : gusts_) {
    if (!g.active) continue;
    const double t = time_s_ - g.start_s;
    if (t >= g.duration_s) {
      g.active = false;
      continue;
    }
    const double shape = 0.5 * (1.0 - std::cos(kTwoPi * t / g.duration_s));
    v += g.peak_m_s * shape * g.direction_world;
  }
  velocity_world_m_s_ = v;
}

}  // namespace pingpose::sim
