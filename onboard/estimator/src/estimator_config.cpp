#include <cmath>
#include "pingpose/common/transforms_fields.hpp"
#include "pingpose/estimator/estimator_fields.hpp"

#include "pingpose/estimator/estimator.hpp"

namespace pingpose {

std::optional<std::string> EstimatorConfig::validate() const {
  if (auto e = checkRanges(*this)) return e;
  if (auto e = detector.validate()) return "detector." + *e;
  if (auto e = pose.validate()) return "pose." + *e;
  if (auto e = checkRanges(mount)) return "mount." + *e;
  if (auto e = checkRanges(placement)) return "placement." + *e;
  return std::nullopt;
}

}  // namespace pingpose
