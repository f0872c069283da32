#include <cmath>

#include "pingpose/estimator/estimator.hpp"

namespace pingpose {

std::optional<std::string> EstimatorConfig::validate() const {
  if (auto e = detector.validate()) return e;
  if (auto e = pose.validate()) return e;
  if (auto e = mount.validate()) return e;
  if (!placement.origin_world_m.allFinite())
    return std::string("pattern_placement.origin: not finite");
  if (!(std::isfinite(min_confidence) && min_confidence >= 0.0 && min_confidence <= 1.0))
    return std::string("estimator.min_confidence: must be in [0, 1]");
  return std::nullopt;
}

}  // namespace pingpose
