#pragma once
// The pose solver's configuration fields with their allowed values (YAML keys under
// estimator.pose): the one list the config reader and PoseConfig::validate() both use.
#include "pingpose/common/config_range.hpp"
#include "pingpose/pose/pose_solver.hpp"

namespace pingpose {

template <class V>
void visitFields(V& v, PoseConfig& p) {
  v.enumeration("root_policy", p.root_policy,
                {{"robust", RootPolicy::kRobust}, {"paper", RootPolicy::kPaper}});
  v.boolean("refine", p.refine);
  v.integer("refine_iterations", p.refine_iterations, IntRange{0, 100});
  v.number("sigma_px", p.sigma_px, Range::above(0.0));
  v.boolean("try_other_assignments", p.try_other_assignments);
  v.number("reassign_above_px", p.reassign_above_px, Range::atLeast(0.0));
}

}  // namespace pingpose
