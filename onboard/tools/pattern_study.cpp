// pingpose-pattern-study: how far the pattern's geometry limits the pose (issue 14, 1b).
// For each candidate pattern, the same seeded views (camera 1-3.5 m from the pattern's
// centre, up to 40 deg off its normal, looking at it with the pattern's L -> R axis down the
// image, +-10 deg of roll; all balls at least 4 px inside the VGA image), Gaussian pixel noise
// on the four projected centres, then:
//   - the maximum-likelihood pose: the smaller squared error of Gauss-Newton from the truth
//     and from the solver's pose (the best least-squares pose the noise allows);
//   - the project's P4P (PoseSolver, default configuration).
// Prints a markdown table: gross-error rate (> 10 cm) of each, and the P4P's median, p95 and
// mean position error and mean rotation error. Deterministic for a given --seed.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/common/transforms.hpp"
#include "pingpose/pose/pose_solver.hpp"

namespace {

using namespace pingpose;

struct Candidate {
  std::string name;
  Pattern pattern;
};

// The default pattern with M and S raised off the board towards the camera (+z_P).
Candidate raised(double m_height_m, double s_height_m) {
  Candidate c;
  c.pattern.markers_m[static_cast<int>(MarkerId::M)].z() = m_height_m;
  c.pattern.markers_m[static_cast<int>(MarkerId::S)].z() = s_height_m;
  if (m_height_m == 0 && s_height_m == 0) {
    c.name = "planar (default)";
  } else {
    char buf[96];
    std::snprintf(buf, sizeof buf, "M %+.0f mm, S %+.0f mm off the board", 1000 * m_height_m,
                  1000 * s_height_m);
    c.name = buf;
  }
  return c;
}

// A view of the pattern (T_camera_pattern) as described above, or false after 1000 draws.
bool sampleView(const CameraModel& cam, const Pattern& pattern, std::mt19937_64* rng,
                Eigen::Isometry3d* T_camera_pattern) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& m : pattern.markers_m) centre += 0.25 * m;
  centre.z() = 0;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double distance = 1.0 + 2.5 * u01(*rng);
    const double cos_off = 1.0 - (1.0 - std::cos(degToRad(40.0))) * u01(*rng);  // uniform cap
    const double azimuth = 2.0 * kPi * u01(*rng);
    const double sin_off = std::sqrt(1.0 - cos_off * cos_off);
    const Eigen::Vector3d eye =
        centre + distance * Eigen::Vector3d(sin_off * std::cos(azimuth),
                                            sin_off * std::sin(azimuth), cos_off);
    const Eigen::Vector3d target =
        centre + Eigen::Vector3d(0.2 * u01(*rng) - 0.1, 0.2 * u01(*rng) - 0.1, 0.0);
    const Eigen::Vector3d z = (target - eye).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d R_pattern_camera;
    R_pattern_camera << x, y, z;
    R_pattern_camera = R_pattern_camera * Eigen::AngleAxisd(degToRad(20.0 * u01(*rng) - 10.0),
                                                            Eigen::Vector3d::UnitZ());
    Eigen::Isometry3d T_pattern_camera = Eigen::Isometry3d::Identity();
    T_pattern_camera.linear() = R_pattern_camera;
    T_pattern_camera.translation() = eye;
    const Eigen::Isometry3d T = T_pattern_camera.inverse(Eigen::Isometry);
    bool inside = true;
    for (const auto& m : pattern.markers_m) {
      Eigen::Vector2d uv;
      const Eigen::Vector3d X = T * m;
      const double margin = 4.0 + cam.fx_px * 0.5 * pattern.ball_diameter_m / X.z();
      inside = inside && cam.project(X, &uv) && uv.x() > margin && uv.y() > margin &&
               uv.x() < cam.width_px - 1 - margin && uv.y() < cam.height_px - 1 - margin;
    }
    if (!inside) continue;
    *T_camera_pattern = T;
    return true;
  }
  return false;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

int main(int argc, char** argv) {
  int poses = 10000;
  std::uint64_t seed = 14;
  double noise_px = 0.3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--poses")
      poses = std::atoi(argv[i + 1]);
    else if (a == "--seed")
      seed = std::strtoull(argv[i + 1], nullptr, 10);
    else if (a == "--noise")
      noise_px = std::strtod(argv[i + 1], nullptr);
    else {
      std::cerr << "usage: pingpose-pattern-study [--poses N] [--seed S] [--noise PX]\n";
      return 2;
    }
  }
  const CameraModel cam = CameraModel::defaultVga();
  const std::vector<Candidate> candidates = {
      raised(0, 0),    raised(0, 0.05),    raised(0, 0.10),    raised(0, 0.15),
      raised(0, 0.20), raised(0.10, 0),    raised(0.15, 0),    raised(0.20, 0),
      raised(0.25, 0), raised(0.15, 0.05), raised(0.15, 0.15),
  };
  std::cout << "Pattern study: " << poses << " views, 1-3.5 m, up to 40 deg off the normal, "
            << noise_px << " px noise, seed " << seed << "; VGA 48 deg\n\n"
            << "| pattern | ML gross (> 10 cm) | P4P gross (> 10 cm) | P4P median cm | P4P p95 cm "
               "| P4P mean cm | P4P mean rotation deg |\n|---|---|---|---|---|---|---|\n";
  for (const Candidate& c : candidates) {
    if (auto err = c.pattern.validate()) {
      std::cout << "| " << c.name << " | invalid: " << *err << " | | | | | |\n";
      continue;
    }
    const PoseSolver solver(cam, c.pattern, PoseConfig{});
    // The same views and noise for every pattern: one generator for the views, one for the
    // noise, both from the seed.
    std::mt19937_64 view_rng(seed), noise_rng(seed ^ 0x5DEECE66DULL);
    std::normal_distribution<double> noise(0.0, noise_px);
    int n = 0, ml_gross = 0, gross = 0;
    std::vector<double> errors;
    double rotation_sum = 0;
    for (int i = 0; i < poses; ++i) {
      Eigen::Isometry3d T;
      if (!sampleView(cam, c.pattern, &view_rng, &T)) continue;
      std::array<Eigen::Vector2d, 4> px;
      for (int m = 0; m < 4; ++m) {
        cam.project(T * c.pattern.markers_m[m], &px[m]);
        px[m] += Eigen::Vector2d(noise(noise_rng), noise(noise_rng));
      }
      ++n;
      const Eigen::Vector3d eye = T.inverse(Eigen::Isometry).translation();
      const PoseEstimate p = solver.solve(px);
      // Maximum likelihood: the better of Gauss-Newton from the truth and from the P4P.
      RefineOptions options;
      options.max_iterations = 50;
      options.min_relative_gain = 1e-9;
      std::array<Eigen::Vector2d, 4> reprojected;
      Eigen::Isometry3d from_truth = T;
      const RefineStats a =
          refinePose(cam, c.pattern.markers_m, px, options, &from_truth, &reprojected);
      Eigen::Isometry3d ml = from_truth;
      if (p.valid) {
        Eigen::Isometry3d from_p4p = p.T_pattern_camera.inverse(Eigen::Isometry);
        const RefineStats b =
            refinePose(cam, c.pattern.markers_m, px, options, &from_p4p, &reprojected);
        if (b.sse_px2 < a.sse_px2) ml = from_p4p;
      }
      ml_gross += (ml.inverse(Eigen::Isometry).translation() - eye).norm() > 0.1;
      if (!p.valid) {
        ++gross;
        errors.push_back(1e9);
        continue;
      }
      const double e = (p.T_pattern_camera.translation() - eye).norm();
      gross += e > 0.1;
      errors.push_back(e);
      rotation_sum += Eigen::AngleAxisd(p.T_pattern_camera.linear() * T.linear()).angle();
    }
    char row[256];
    std::snprintf(
        row, sizeof row, "| %s | %.2f %% | %.2f %% | %.2f | %.2f | %.2f | %.3f |\n", c.name.c_str(),
        100.0 * ml_gross / n, 100.0 * gross / n, 100 * percentile(errors, 0.5),
        100 * percentile(errors, 0.95),
        [&] {
          double s = 0;
          int k = 0;
          for (double e : errors)
            if (e < 1e8) s += e, ++k;
          return k ? 100 * s / k : 0.0;
        }(),
        radToDeg(rotation_sum / std::max(1, n)));
    std::cout << row << std::flush;
  }
  return 0;
}
