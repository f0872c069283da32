#include "pingpose/control/pid.hpp"
#include "pingpose/control/control_fields.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "pingpose/common/transforms.hpp"

namespace pingpose {

std::optional<std::string> PidGains::validate(const std::string& prefix) const {
  if (auto e = checkRanges(*this)) return prefix + "." + *e;
  if (std::isnan(output_min) || std::isnan(output_max) || !(output_min < output_max))
    return prefix + ".output_min: must be below output_max";
  return std::nullopt;
}

void Pid::setGains(const PidGains& gains) {
  assert(!gains.validate());
  gains_ = gains;
  integral_ = std::clamp(integral_, -gains_.integral_limit, gains_.integral_limit);
}

void Pid::resetIntegral() {
  integral_ = 0;
}

void Pid::resetDerivative() {
  have_last_measurement_ = false;
  have_rate_ = false;
  rate_filtered_ = 0;
}

void Pid::reset() {
  const long rejected = status_.rejected_inputs;
  integral_ = 0;
  have_last_measurement_ = false;
  have_rate_ = false;
  rate_filtered_ = 0;
  status_ = PidStatus{};
  status_.rejected_inputs = rejected;
}

void Pid::setIntegral(double integral) {
  if (!std::isfinite(integral)) return;
  integral_ = std::clamp(integral, -gains_.integral_limit, gains_.integral_limit);
}

double Pid::update(double setpoint, double measurement, double dt_s,
                   std::optional<double> measurement_rate) {
  const bool finite = std::isfinite(setpoint) && std::isfinite(measurement) &&
                      std::isfinite(dt_s) && dt_s > 0 &&
                      (!measurement_rate || std::isfinite(*measurement_rate));
  if (!finite) {
    ++status_.rejected_inputs;
    return status_.output;
  }

  double error = setpoint - measurement;
  if (gains_.wrap_angle) error = wrapAngle(error);

  // Rate of the measurement: supplied, or the finite difference (none on the first step).
  std::optional<double> rate = measurement_rate;
  if (!rate && have_last_measurement_) {
    double delta = measurement - last_measurement_;
    if (gains_.wrap_angle) delta = wrapAngle(delta);
    rate = delta / dt_s;
  }
  last_measurement_ = measurement;
  have_last_measurement_ = true;
  if (rate) {
    if (!have_rate_ || gains_.derivative_cutoff_hz <= 0) {
      rate_filtered_ = *rate;
    } else {
      // Exact discretisation of the first-order low-pass, so any dt is fine.
      const double alpha = 1.0 - std::exp(-2.0 * kPi * gains_.derivative_cutoff_hz * dt_s);
      rate_filtered_ += alpha * (*rate - rate_filtered_);
    }
    have_rate_ = true;
  }

  const double p = gains_.kp * error;
  const double d = have_rate_ ? -gains_.kd * rate_filtered_ : 0.0;
  const double increment = gains_.ki * error * dt_s;
  const double candidate =
      std::clamp(integral_ + increment, -gains_.integral_limit, gains_.integral_limit);
  const double unclipped = p + candidate + d;
  // Conditional integration: do not integrate further into a saturated output.
  const bool winding_up = (unclipped > gains_.output_max && increment > 0) ||
                          (unclipped < gains_.output_min && increment < 0);
  if (!winding_up) integral_ = candidate;

  const double raw = p + integral_ + d;
  const double output = std::clamp(raw, gains_.output_min, gains_.output_max);
  status_.p = p;
  status_.i = integral_;
  status_.d = d;
  status_.output = output;
  status_.saturated = output != raw;
  return output;
}

}  // namespace pingpose
