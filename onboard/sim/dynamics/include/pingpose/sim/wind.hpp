#pragma once
// Seeded wind model for the simulator: first-order Gauss-Markov turbulence per world axis
// plus random discrete gusts. Deterministic: the same seed and the same sequence of step()
// calls give bit-identical wind.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <random>
#include <string>

namespace pingpose::sim {

struct WindParams {
  // Constant mean wind in W, m/s.
  Eigen::Vector3d mean_world_m_s = Eigen::Vector3d::Zero();
  // Turbulence: stationary standard deviation per world axis (X, Y, Z), m/s, and the
  // correlation time (autocorrelation exp(-|lag| / tau)), s. Sigma 0 turns an axis off.
  Eigen::Vector3d turbulence_sigma_m_s = Eigen::Vector3d::Constant(0.3);
  double turbulence_tau_s = 2.0;
  // Gusts: a Poisson process of rate gust_rate_hz (0 = none). Each gust has a peak speed
  // uniform in [0, gust_max_m_s], a duration uniform in [gust_min_duration_s,
  // gust_max_duration_s], a 1-cos profile, and a uniformly random direction: horizontal
  // when gust_horizontal_only, else uniform on the sphere. Gusts may overlap.
  double gust_rate_hz = 0.1;
  double gust_max_m_s = 1.0;
  double gust_min_duration_s = 1.0;
  double gust_max_duration_s = 2.0;
  bool gust_horizontal_only = true;

  // Empty when valid, else a message naming the key (sim.wind.*).
  std::optional<std::string> validate() const;

  // No turbulence, no gusts (mean wind kept).
  static WindParams calm();
};

class Wind {
 public:
  // params must validate(). The turbulence starts in its stationary distribution.
  Wind(WindParams params, uint64_t seed);

  // Wind velocity in W at the current time, m/s.
  Eigen::Vector3d velocity_world_m_s() const { return velocity_world_m_s_; }
  // Turbulence part only (no mean, no gusts), m/s; for statistics and logging.
  const Eigen::Vector3d& turbulence_world_m_s() const { return turbulence_world_m_s_; }

  // Advances by dt_s > 0 (exact discretisation of the Gauss-Markov process, so any dt is
  // fine). No heap allocation.
  void step(double dt_s);

  const WindParams& params() const { return params_; }
  // New parameters (must validate()) from now on, the clock and the random sequence kept.
  // An axis whose turbulence sigma becomes 0 is still at once; with gust_rate_hz 0 and no
  // turbulence (calm) the gusts under way end too: still air now, not after they decay.
  void setParams(const WindParams& params);
  // A gust now: peak_m_s (> 0) along direction_world (normalised here), the 1 - cos profile
  // over duration_s (> 0). false when kMaxGusts are already blowing.
  bool startGust(const Eigen::Vector3d& direction_world, double peak_m_s, double duration_s);
  double time_s() const { return time_s_; }

 private:
  struct Gust {
    Eigen::Vector3d direction_world = Eigen::Vector3d::Zero();
    double peak_m_s = 0;
    double start_s = 0;
    double duration_s = 0;
    bool active = false;
  };
  static constexpr int kMaxGusts = 8;

  void updateVelocity();

  WindParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  Eigen::Vector3d turbulence_world_m_s_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_world_m_s_ = Eigen::Vector3d::Zero();
  Gust gusts_[kMaxGusts];
  double time_s_ = 0;
};

}  // namespace pingpose::sim
