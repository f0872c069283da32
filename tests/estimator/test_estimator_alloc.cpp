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
  // And one with 16 loose balls, more candidates than the search takes without pruning.
  sim::RenderConfig clutter;
  for (int i = 0; i < 16; ++i)
    clutter.distractors.push_back(
        {Eigen::Vector3d(-0.25 + 0.12 * (i % 4), -0.55 + 0.37 * (i / 4), 0.2 + 0.05 * (i % 3)),
         0.03 + 0.005 * (i % 3),
         {0.02, 0.30, 0.95}});
  frames.emplace_back();
  sim::Renderer(cam, Pattern{}, clutter)
      .render(sim::cameraFromVehicle(makeT_world_body({1.4, 0.0, 0.8}, 0, 0, kPi)), 7,
              &frames.back(), &truth);
  Estimator est(cam, Pattern{}, EstimatorConfig{});
  auto view = [](const cv::Mat& m) {
    return ImageView{m.data, m.cols, m.rows, static_cast<int>(m.step[0]), PixelFormat::kRggb};
  };
  est.process(view(frames[0]));  // warm-up
  // The cluttered frame sizes the search's buffers (the warm-up of that path).
  ASSERT_GT(est.process(view(frames.back())).detection.num_candidates, 8);
  int found = 0, searched = 0;
  test::startCountingAllocations();
  for (int round = 0; round < 3; ++round)
    for (const auto& f : frames) {
      const Estimate& e = est.process(view(f));
      found += e.found;
      searched += e.subsets_solved > 1;
    }
  EXPECT_EQ(test::stopCountingAllocations(), 0);
  // Frames 1-3 and the cluttered one; frames 4 and 5 (2.4 and 2.7 m, frontal) are refused
  // as too uncertain by the planar pattern's conditioning (docs/estimator-math.md).
  EXPECT_GE(found, 12);
  EXPECT_GE(searched, 3);
}

}  // namespace
}  // namespace pingpose
