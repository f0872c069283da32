#pragma once
// The estimator's and the pose filter's configuration fields with their allowed values
// (YAML sections estimator and filter): the one list the config reader and validate() use.
#include "pingpose/common/config_range.hpp"
#include "pingpose/detector/detector_fields.hpp"
#include "pingpose/estimator/estimator.hpp"
#include "pingpose/estimator/pose_filter.hpp"
#include "pingpose/pose/pose_fields.hpp"

namespace pingpose {

template <class V>
void visitFields(V& v, SelectionConfig& s) {
  v.enumeration("mode", s.mode,
                {{"geometry", SelectionMode::kGeometry}, {"paper", SelectionMode::kPaper}});
  v.number("centre_noise_px", s.centre_noise_px, Range::above(0.0));
  v.number("max_position_error_m", s.max_position_error_m, Range::above(0.0));
  v.number("radius_noise", s.radius_noise, Range::closed(0.0, 1.0));
  v.integer("prune_above_candidates", s.prune_above_candidates, IntRange{4, 1000});
  v.integer("max_subsets", s.max_subsets, IntRange{1, 1000000});
}

// The estimator section; mount and placement are read from their own sections.
template <class V>
void visitFields(V& v, EstimatorConfig& c) {
  v.number("min_confidence", c.min_confidence, Range::closed(0.0, 1.0));
  auto detector = v.child("detector");
  visitFields(detector, c.detector);
  auto pose = v.child("pose");
  visitFields(pose, c.pose);
  auto selection = v.child("selection");
  visitFields(selection, c.selection);
}

template <class V>
void visitFields(V& v, PoseFilterConfig& f) {
  v.boolean("enabled", f.enabled);
  v.number("accel_noise_m_s2", f.accel_noise_m_s2, Range::above(0.0));
  v.number("yaw_accel_noise_rad_s2", f.yaw_accel_noise_rad_s2, Range::above(0.0));
  v.number("position_noise_m", f.position_noise_m, Range::above(0.0));
  v.number("yaw_noise_rad", f.yaw_noise_rad, Range::above(0.0));
  v.number("gate_sigma", f.gate_sigma, Range::above(0.0));
  v.integer("max_refused", f.max_refused, IntRange{0, 1000});
  v.number("max_gap_s", f.max_gap_s, Range::above(0.0));
}

}  // namespace pingpose
