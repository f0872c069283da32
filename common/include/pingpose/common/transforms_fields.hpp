#pragma once
// The camera mount's and the pattern placement's configuration fields with their allowed
// values: the one list the config reader and validate() both use.
#include <numbers>

#include "pingpose/common/config_range.hpp"
#include "pingpose/common/transforms.hpp"

namespace pingpose {

template <class V>
void visitFields(V& v, CameraMount& m) {
  v.vec3("position_body_m", m.position_body_m);
  v.number("tilt_up_rad", m.tilt_up_rad, Range::open(-std::numbers::pi / 2, std::numbers::pi / 2));
}

template <class V>
void visitFields(V& v, PatternPlacement& p) {
  v.vec3("origin_world_m", p.origin_world_m);
}

}  // namespace pingpose
