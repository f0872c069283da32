#pragma once
// Rendered frames of the default rig for the detector tests and the detector tool.
#include <cmath>
#include <random>

#include "pingpose/common/pattern.hpp"
#include "pingpose/common/transforms.hpp"
#include "pingpose/detector/detector.hpp"
#include "pingpose/sim/renderer.hpp"

namespace pingpose::test {

inline Pattern defaultPattern() {
  auto p = loadPatternFile(defaultPatternPath());
  return p.ok() ? p.value() : Pattern{};
}

// Vehicle at (x, y, z) in W facing the pattern, heading offset and tilt in radians.
inline Eigen::Isometry3d vehiclePose(double x, double y, double z, double dyaw = 0, double roll = 0,
                                     double pitch = 0) {
  return sim::cameraFromVehicle(
      makeT_world_body(Eigen::Vector3d(x, y, z), roll, pitch, kPi + dyaw));
}

struct CentreErrors {
  double sum_bbox = 0, sum_fit = 0, sum_sub = 0, max_bbox = 0, max_fit = 0, max_sub = 0;
  int n = 0, frames = 0, frames_ok = 0;
  void add(const DetectionResult& r, const sim::RenderTruth& t) {
    ++frames;
    if (r.num_markers != 4) return;
    ++frames_ok;
    for (int i = 0; i < 4; ++i) {
      const MarkerBlob& m = r.markers[i];
      double best = 1e9;
      int j = 0;
      for (int k = 0; k < 4; ++k)
        if ((t.marker_px[k] - m.bbox_centre_px).norm() < best)
          best = (t.marker_px[k] - m.bbox_centre_px).norm(), j = k;
      const double eb = (m.bbox_centre_px - t.marker_px[j]).norm();
      const double ef = (m.fitted_centre_px - t.marker_px[j]).norm();
      const double es = (m.subpixel_centre_px - t.marker_px[j]).norm();
      sum_bbox += eb, sum_fit += ef, sum_sub += es, ++n;
      max_bbox = std::max(max_bbox, eb), max_fit = std::max(max_fit, ef),
      max_sub = std::max(max_sub, es);
    }
  }
  double meanBbox() const { return n ? sum_bbox / n : 0; }
  double meanFit() const { return n ? sum_fit / n : 0; }
  double meanSub() const { return n ? sum_sub / n : 0; }
};

}  // namespace pingpose::test
