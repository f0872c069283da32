// The estimator allocates nothing per frame after the first frame of a given size.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "pingpose/estimator/estimator.hpp"
#include "pingpose/sim/renderer.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace pingpose {
namespace {

TEST(EstimatorAllocation, NoHeapAllocationPerFrameAfterWarmUp) {
  const CameraModel cam = CameraModel::defaultVga();
  sim::Renderer renderer(cam, Pattern{}, sim::RenderConfig{});
  std::vector<cv::Mat> frames(6);
  sim::RenderTruth truth;
  for (int i = 0; i < 6; ++i) {
    const auto T = makeT_world_body({1.2 + 0.3 * i, 0.1 * (i - 3), 0.5 + 0.1 * i}, 0.02 * i,
                                    -0.01 * i, kPi + 0.05 * (i - 3));
    renderer.render(sim::cameraFromVehicle(T), i, &frames[i], &truth);
  }
  // A frame with nothing in it exercises the failure paths too.
  frames.push_back(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)));
  Estimator est(cam, Pattern{}, EstimatorConfig{});
  auto view = [](const cv::Mat& m) {
    return ImageView{m.data, m.cols, m.rows, static_cast<int>(m.step[0]), PixelFormat::kRggb};
  };
  est.process(view(frames[0]));  // warm-up
  int found = 0;
  g_counting = true;
  for (int round = 0; round < 3; ++round)
    for (const auto& f : frames) found += est.process(view(f)).found;
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GE(found, 15);
}

}  // namespace
}  // namespace pingpose
