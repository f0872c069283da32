// pingpose-accuracy: the estimator's accuracy over the operating range on rendered frames,
// as a markdown table (docs/benchmarks.md). Deterministic for a given --seed.
#include <cstdlib>
#include <iostream>
#include <string>

#include "pingpose/eval/accuracy.hpp"

int main(int argc, char** argv) {
  using namespace pingpose;
  eval::AccuracyOptions opt;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--frames")
      opt.frames = std::atoi(argv[i + 1]);
    else if (a == "--seed")
      opt.seed = std::strtoull(argv[i + 1], nullptr, 10);
    else {
      std::cerr << "usage: pingpose-accuracy [--frames N] [--seed S]\n";
      return 2;
    }
  }
  const CameraModel camera = CameraModel::defaultVga();
  const Pattern pattern;

  struct Variant {
    const char* label;
    RootPolicy policy;
    CentreMethod centre;
    bool refine;
    PixelFormat format = PixelFormat::kRggb;
  };
  const Variant variants[] = {
      {"default: robust roots, sub-pixel centre, refined", RootPolicy::kRobust,
       CentreMethod::kSubpixel, true},
      {"robust roots, sub-pixel centre, no refinement", RootPolicy::kRobust,
       CentreMethod::kSubpixel, false},
      {"robust roots, bounding-box centre, refined", RootPolicy::kRobust,
       CentreMethod::kBoundingBox, true},
      {"paper: largest root, bounding-box centre, no refinement", RootPolicy::kPaper,
       CentreMethod::kBoundingBox, false},
      {"default on BGR frames (a demosaicing camera)", RootPolicy::kRobust, CentreMethod::kSubpixel,
       true, PixelFormat::kBgr},
  };
  std::cout << "Operating range: distance 0.6-3.5 m, lateral +-1 m, height 0.1-1.4 m, yaw +-30 "
               "deg, roll/pitch +-15 deg; VGA rggb unless noted, nominal noise; "
            << opt.frames << " frames, seed " << opt.seed << "\n\n"
            << eval::AccuracyReport::markdownHeader();
  for (const Variant& v : variants) {
    EstimatorConfig config;
    config.pose.root_policy = v.policy;
    config.pose.refine = v.refine;
    config.detector.centre_method = v.centre;
    eval::AccuracyOptions o = opt;
    o.render.format = v.format;
    const eval::AccuracyReport r = eval::measureAccuracy(camera, pattern, config, o);
    std::cout << r.markdownRow(v.label) << std::flush;
  }
  return 0;
}
