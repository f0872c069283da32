// Quick speed check of the renderer: median time per frame over a short flight-like pose
// sequence, for VGA (default rig) and full HD. Not a test; run it from a Release build.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "pingpose/sim/renderer.hpp"

namespace {

double medianMs(pingpose::sim::Renderer* r, int frames, bool moving = false) {
  using namespace pingpose;
  std::vector<double> ms;
  cv::Mat img;
  sim::RenderTruth truth;
  for (int i = 0; i < frames; ++i) {
    const double s = 0.02 * i;
    const Eigen::Isometry3d T_world_body =
        makeT_world_body(Eigen::Vector3d(1.6 + 0.2 * std::sin(s), 0.1 * std::cos(1.3 * s), 0.8),
                         0.03 * std::sin(s), 0.02, kPi + 0.05 * std::sin(0.7 * s));
    const Eigen::Isometry3d T = sim::cameraFromVehicle(T_world_body);
    // Moving: 1 m/s sideways over a 1/60 s exposure.
    Eigen::Isometry3d T_close = T;
    if (moving) T_close.translation().x() += 1.0 / 60.0;
    const auto t0 = std::chrono::steady_clock::now();
    r->render(T, T_close, static_cast<std::uint64_t>(i), &img, &truth);
    const auto t1 = std::chrono::steady_clock::now();
    if (i >= 5) ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

int main() {
  using namespace pingpose;
  const int frames = 205;
  {
    const auto t0 = std::chrono::steady_clock::now();
    sim::Renderer r(CameraModel::defaultVga(), Pattern{}, sim::RenderConfig{});
    const auto t1 = std::chrono::steady_clock::now();
    std::printf("construction (VGA, with room textures): %.1f ms\n",
                std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  for (PixelFormat f : {PixelFormat::kRggb, PixelFormat::kBgr}) {
    sim::RenderConfig cfg;
    cfg.format = f;
    sim::Renderer vga(CameraModel::defaultVga(), Pattern{}, cfg);
    std::printf("VGA %s: median %.3f ms/frame\n", std::string(pixelFormatName(f)).c_str(),
                medianMs(&vga, frames));
    cfg.motion_blur_samples = 4;
    sim::Renderer blur(CameraModel::defaultVga(), Pattern{}, cfg);
    std::printf("VGA %s, moving, 4 blur samples: median %.3f ms/frame\n",
                std::string(pixelFormatName(f)).c_str(), medianMs(&blur, 25, true));
    cfg.motion_blur_samples = 1;
    sim::Renderer hd(CameraModel::withOpeningAngle(1920, 1080, degToRad(48.0)), Pattern{}, cfg);
    std::printf("1920x1080 %s: median %.3f ms/frame\n", std::string(pixelFormatName(f)).c_str(),
                medianMs(&hd, 45));
  }
  return 0;
}
