// Detector measurements (not a test): speed on a rendered VGA frame at 1.6 m, centre
// errors over rendered poses, and what it finds on photographs without the pattern.
//   detector_tool [photo directory]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <vector>

#include "render_helpers.hpp"
#include "synth.hpp"

using namespace pingpose;

static double medianTimeUs(MarkerDetector& d, const ImageView& v, int runs) {
  std::vector<double> t(static_cast<std::size_t>(runs));
  DetectionResult r;
  for (int i = 0; i < 50; ++i) d.detect(v, &r);
  for (int i = 0; i < runs; ++i) {
    const auto a = std::chrono::steady_clock::now();
    d.detect(v, &r);
    const auto b = std::chrono::steady_clock::now();
    t[static_cast<std::size_t>(i)] = std::chrono::duration<double, std::micro>(b - a).count();
  }
  std::nth_element(t.begin(), t.begin() + runs / 2, t.end());
  return t[static_cast<std::size_t>(runs / 2)];
}

int main(int argc, char** argv) {
  const CameraModel cam = CameraModel::defaultVga();
  for (PixelFormat f : {PixelFormat::kRggb, PixelFormat::kBgr}) {
    sim::RenderConfig rc;
    rc.format = f;
    sim::Renderer renderer(cam, test::defaultPattern(), rc);
    cv::Mat img;
    sim::RenderTruth truth;
    renderer.render(test::vehiclePose(1.6, 0.0, 0.8), 1, &img, &truth);
    for (CentreMethod m : {CentreMethod::kSubpixel, CentreMethod::kBoundingBox}) {
      DetectorConfig c;
      c.centre_method = m;
      MarkerDetector d(c, cam);
      DetectionResult r;
      d.detect(test::viewOf(img, f), &r);
      std::printf("%s %s at 1.6 m: %d markers, median %.1f us\n",
                  std::string(pixelFormatName(f)).c_str(),
                  m == CentreMethod::kSubpixel ? "subpixel" : "bbox", r.num_markers,
                  medianTimeUs(d, test::viewOf(img, f), 3000));
    }
  }
  for (PixelFormat f : {PixelFormat::kRggb, PixelFormat::kBgr}) {
    sim::RenderConfig rc;
    rc.format = f;
    sim::Renderer renderer(cam, test::defaultPattern(), rc);
    MarkerDetector d(DetectorConfig{}, cam);
    std::mt19937 rng(29);
    std::uniform_real_distribution<double> dist(0.6, 3.5), u(-1, 1);
    test::CentreErrors e;
    for (int k = 0; k < 300; ++k) {
      const double x = dist(rng), y = 0.15 * x * u(rng), z = 0.8 + 0.1 * x * u(rng);
      const double yaw = 0.15 * u(rng), roll = 0.05 * u(rng), pitch = 0.05 * u(rng);
      cv::Mat img;
      sim::RenderTruth truth;
      renderer.render(test::vehiclePose(x, y, z, yaw, roll, pitch), 1000 + k, &img, &truth);
      if (!std::all_of(truth.marker_visible.begin(), truth.marker_visible.end(),
                       [](bool v) { return v; }))
        continue;
      DetectionResult r;
      d.detect(test::viewOf(img, f), &r);
      e.add(r, truth);
    }
    std::printf(
        "%s poses 0.6-3.5 m: %d/%d frames with 4 markers; centre error px: bbox mean %.3f max "
        "%.3f | fit mean %.3f max %.3f | subpixel (corrected) mean %.3f max %.3f\n",
        std::string(pixelFormatName(f)).c_str(), e.frames_ok, e.frames, e.meanBbox(), e.max_bbox,
        e.meanFit(), e.max_fit, e.meanSub(), e.max_sub);
  }
  const std::string dir = argc > 1 ? argv[1] : "/usr/share/doc/opencv-doc/examples/data";
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const auto ext = entry.path().extension().string();
    if (ext == ".jpg" || ext == ".png") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& p : files) {
    const cv::Mat img = cv::imread(p.string(), cv::IMREAD_COLOR);
    if (img.empty() || img.cols < 4 || img.rows < 4) continue;
    MarkerDetector d(DetectorConfig{}, CameraModel::withOpeningAngle(img.cols, img.rows, 0.84));
    DetectionResult r;
    d.detect(test::viewOf(img, PixelFormat::kBgr), &r);
    if (r.regions == 0) continue;
    std::printf("%-28s %4dx%-4d regions %3d circular %d (size %d aspect %d circle %d)\n",
                p.filename().string().c_str(), img.cols, img.rows, r.regions, r.circular_regions,
                r.rejected_size, r.rejected_aspect, r.rejected_circle);
  }
  return 0;
}
