#pragma once
// The renderer's configuration fields with their allowed values (YAML section sim.render):
// the one list the config reader and RenderConfig::validate() use. The distractors, clutter
// patches and void colour are set from code and checked by validate() alone.
#include "pingpose/common/config_range.hpp"
#include "pingpose/common/image_fields.hpp"
#include "pingpose/sim/renderer.hpp"

namespace pingpose::sim {

template <class V>
void visitFields(V& v, RenderConfig& c) {
  constexpr Range kColour = Range::closed(0.0, 1.0);
  visitPixelFormat(v, "format", c.format);
  v.vec3("ball_bgr", c.ball_bgr, kColour);
  v.vec3("board_bgr", c.board_bgr, kColour);
  v.number("board_margin_m", c.board_margin_m, Range::closedOpen(0.0, 10.0));
  v.vec3("light_dir_pattern", c.light_dir_pattern);
  v.number("ambient", c.ambient, Range::atLeast(0.0));
  v.number("diffuse", c.diffuse, Range::atLeast(0.0));
  v.number("exposure_scale", c.exposure_scale, Range::above(0.0));
  v.boolean("background", c.background);
  v.u32("background_seed", c.background_seed);
  // Beyond the board (0.05 m behind the pattern).
  v.number("wall_distance_m", c.wall_distance_m, Range::above(0.05));
  v.number("floor_distance_m", c.floor_distance_m, Range::above(0.0));
  v.integer("motion_blur_samples", c.motion_blur_samples, IntRange{1, 64});
  v.integer("edge_supersampling", c.edge_supersampling, IntRange{1, 8});
  v.boolean("noise", c.noise);
  v.number("read_noise_dn", c.read_noise_dn, Range::atLeast(0.0));
  v.number("shot_noise_gain_e_per_dn", c.shot_noise_gain_e_per_dn, Range::above(0.0));
}

}  // namespace pingpose::sim
