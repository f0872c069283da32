#pragma once
// The detector's configuration fields, each with its allowed values: the one list the config
// reader (YAML keys under estimator.detector) and DetectorConfig::validate() both use.
#include "pingpose/common/config_range.hpp"
#include "pingpose/detector/detector.hpp"

namespace pingpose {

// 0 (no limit), or at least one region per marker; Detector's constructor clamps to this.
inline constexpr IntRange kMaxRegionsRange{0, 100000};

template <class V>
void visitFields(V& v, ColourThresholds& c) {
  v.number("hue_min_deg", c.hue_min_deg, Range::closed(-180.0, 360.0));
  v.number("hue_max_deg", c.hue_max_deg, Range::closed(-180.0, 360.0));
  v.number("min_saturation", c.min_saturation, Range::closed(0.0, 1.0));
  v.number("min_value", c.min_value, Range::closed(0.0, 1.0));
}

template <class V>
void visitFields(V& v, DetectorConfig& d) {
  v.integer("grid_step_px", d.grid_step_px, IntRange{1, 64});
  auto colour = v.child("colour");
  visitFields(colour, d.colour);
  v.integer("min_region_pixels", d.min_region_pixels, IntRange{1, 1 << 24});
  v.integer("max_region_pixels", d.max_region_pixels, IntRange{1, 1 << 24});
  v.integer("min_bbox_px", d.min_bbox_px, IntRange{1, 4096});
  v.number("max_aspect_ratio", d.max_aspect_ratio, Range::atLeast(1.0));
  v.integer("rht_iterations", d.rht_iterations, IntRange{1, 10000});
  v.number("rht_tolerance_px", d.rht_tolerance_px, Range::open(0.0, 100.0));
  v.number("rht_relative_tolerance", d.rht_relative_tolerance, Range::closedOpen(0.0, 1.0));
  v.number("min_circle_support", d.min_circle_support, Range::closed(0.0, 1.0));
  v.number("min_disc_area_ratio", d.min_disc_area_ratio, Range::closed(0.0, 1.0));
  v.number("max_disc_area_ratio", d.max_disc_area_ratio, Range::closed(1.0, 100.0));
  v.number("max_bbox_fill", d.max_bbox_fill, Range::openClosed(0.0, 1.0));
  v.enumeration("centre_method", d.centre_method,
                {{"subpixel", CentreMethod::kSubpixel}, {"bbox", CentreMethod::kBoundingBox}});
  v.integer("max_regions", d.max_regions, kMaxRegionsRange);
  v.u64("seed", d.seed);
}

}  // namespace pingpose
