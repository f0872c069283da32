// The estimator allocates nothing per frame after the first frame of a given size.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "pingpose/estimator/estimator.hpp"
#include "pingpose/sim/renderer.hpp"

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
  test::startCountingAllocations();
  for (int round = 0; round < 3; ++round)
    for (const auto& f : frames) found += est.process(view(f)).found;
  EXPECT_EQ(test::stopCountingAllocations(), 0);
  EXPECT_GE(found, 15);
}

}  // namespace
}  // namespace pingpose
