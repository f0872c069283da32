#pragma once
// One PID loop, in the style of PX4's rate control: a pure class with explicit time steps.
// Derivative on the measurement (a setpoint step gives no derivative kick), first-order
// low-pass on the derivative, integrator clamp and conditional integration (anti-windup),
// output limits, non-finite input dropped, live gain changes without a bump.
#include <limits>
#include <optional>
#include <string>

namespace pingpose {

struct PidGains {
  double kp = 0;  // output per unit error
  double ki = 0;  // output per (unit error * s)
  double kd = 0;  // output per (unit measurement / s); acts on -d(measurement)/dt
  // |integral term| <= integral_limit (in output units), >= 0.
  double integral_limit = std::numeric_limits<double>::infinity();
  double output_min = -std::numeric_limits<double>::infinity();
  double output_max = std::numeric_limits<double>::infinity();
  // First-order low-pass on the derivative, Hz; 0 = no filter.
  double derivative_cutoff_hz = 0;
  // Treat setpoint and measurement as angles: error and measurement differences are wrapped
  // to (-pi, pi].
  bool wrap_angle = false;

  // Empty when valid, else a message naming the key, prefixed with key_prefix.
  std::optional<std::string> validate(const std::string& key_prefix = "pid") const;
};

// Terms of the last accepted update, for logging.
struct PidStatus {
  double p = 0, i = 0, d = 0;
  double output = 0;
  bool saturated = false;    // output was clipped to [output_min, output_max]
  long rejected_inputs = 0;  // updates ignored for non-finite input or dt <= 0
};

class Pid {
 public:
  Pid() = default;
  explicit Pid(const PidGains& gains) { setGains(gains); }

  // Live change. The integrator stores the integral of ki*e (not of e), so changing ki does
  // not move the output; it is re-clamped to the new integral_limit. The derivative filter
  // keeps its state. gains must validate().
  void setGains(const PidGains& gains);
  const PidGains& gains() const { return gains_; }

  // One step of dt_s seconds (> 0). measurement_rate, when given, is d(measurement)/dt
  // (e.g. a velocity estimate) and replaces the finite difference; it is low-passed like
  // the finite difference. output = clamp(kp e + I - kd * filtered rate). With any input
  // non-finite or dt_s <= 0 it changes nothing, counts the rejection, and returns the last
  // output. No heap allocation.
  double update(double setpoint, double measurement, double dt_s,
                std::optional<double> measurement_rate = std::nullopt);

  // Clears the integral only.
  void resetIntegral();
  // Forgets the derivative memory (last measurement, filter state), e.g. after a gap in
  // the measurements, so the next finite difference does not span the gap.
  void resetDerivative();
  // Forgets everything (integral, derivative memory, last output), keeps the gains.
  void reset();
  // Presets the integral term (output units), clamped to integral_limit; e.g. a trim.
  void setIntegral(double integral);

  const PidStatus& status() const { return status_; }
  double output() const { return status_.output; }

 private:
  PidGains gains_;
  PidStatus status_;
  double integral_ = 0;  // integral of ki*e dt, output units
  double last_measurement_ = 0;
  bool have_last_measurement_ = false;
  double rate_filtered_ = 0;
  bool have_rate_ = false;
};

}  // namespace pingpose
