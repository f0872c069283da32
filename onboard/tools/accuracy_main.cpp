// pingpose-accuracy: the estimator's accuracy over the operating range on rendered frames,
// as a markdown table (docs/benchmarks.md). Deterministic for a given --seed.
#include <cstdlib>
#include <iostream>
#include <string>

#include "pingpose/eval/accuracy.hpp"

namespace {

// Issue 14's marker-selection table: the geometric search against the paper's four largest
// regions, on clean frames and with loose orange balls in view.
int selectionTable(const pingpose::CameraModel& camera, const pingpose::Pattern& pattern,
                   const pingpose::eval::AccuracyOptions& opt) {
  using namespace pingpose;
  std::cout << "Marker selection: operating range as below, VGA rggb, nominal noise, loose "
               "orange spheres (0.02-0.06 m, 0.4-5 m away) in view; "
            << opt.frames << " frames, seed " << opt.seed << "\n\n"
            << eval::AccuracyReport::selectionHeader();
  for (int balls : {0, 10, 30, 60}) {
    for (SelectionMode mode : {SelectionMode::kGeometry, SelectionMode::kPaper}) {
      EstimatorConfig config;
      config.selection.mode = mode;
      eval::AccuracyOptions o = opt;
      o.distractor_balls = balls;
      const eval::AccuracyReport r = eval::measureAccuracy(camera, pattern, config, o);
      const std::string label = std::string(mode == SelectionMode::kPaper ? "paper" : "geometry") +
                                ", " + std::to_string(balls) + " loose balls";
      std::cout << r.selectionRow(label) << std::flush;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pingpose;
  eval::AccuracyOptions opt;
  bool selection = false;
  std::string pattern_path;
  const char* usage =
      "usage: pingpose-accuracy [--frames N] [--seed S] [--pattern FILE] [--selection]\n";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--selection") {
      selection = true;
      continue;
    }
    if (i + 1 >= argc) {
      std::cerr << usage;
      return 2;
    }
    const std::string v = argv[++i];
    if (a == "--frames")
      opt.frames = std::atoi(v.c_str());
    else if (a == "--seed")
      opt.seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (a == "--pattern")
      pattern_path = v;
    else {
      std::cerr << usage;
      return 2;
    }
  }
  const CameraModel camera = CameraModel::defaultVga();
  Pattern pattern;
  if (!pattern_path.empty()) {
    auto p = loadPatternFile(pattern_path);
    if (!p) {
      std::cerr << "pingpose-accuracy: " << p.error() << "\n";
      return 2;
    }
    pattern = p.value();
  }
  if (selection) return selectionTable(camera, pattern, opt);

  struct Variant {
    const char* label;
    RootPolicy policy;
    CentreMethod centre;
    bool refine;
    PixelFormat format = PixelFormat::kRggb;
    // The bounding-box rows keep the paper's selection and confidence: the geometric
    // confidence's noise model is the sub-pixel centres' (docs/estimator-math.md).
    SelectionMode selection = SelectionMode::kGeometry;
  };
  const Variant variants[] = {
      {"default: robust roots, sub-pixel centre, refined", RootPolicy::kRobust,
       CentreMethod::kSubpixel, true},
      {"robust roots, sub-pixel centre, no refinement", RootPolicy::kRobust,
       CentreMethod::kSubpixel, false},
      {"robust roots, bounding-box centre, refined (four largest, paper's confidence)",
       RootPolicy::kRobust, CentreMethod::kBoundingBox, true, PixelFormat::kRggb,
       SelectionMode::kPaper},
      {"paper: four largest, largest root, bounding-box centre, no refinement", RootPolicy::kPaper,
       CentreMethod::kBoundingBox, false, PixelFormat::kRggb, SelectionMode::kPaper},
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
    config.selection.mode = v.selection;
    eval::AccuracyOptions o = opt;
    o.render.format = v.format;
    const eval::AccuracyReport r = eval::measureAccuracy(camera, pattern, config, o);
    std::cout << r.markdownRow(v.label) << std::flush;
  }
  return 0;
}
