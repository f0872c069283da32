// The agent on recorded footage: an image directory and a video file as camera sources,
// estimate only (vehicle: none).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "pingpose/agent/runtime.hpp"

namespace pingpose::agent {
namespace {

namespace fs = std::filesystem;

std::vector<cv::Mat> renderFrames(PixelFormat format, int n) {
  sim::RenderConfig rc;
  rc.format = format;
  sim::Renderer r(CameraModel::defaultVga(), Pattern{}, rc);
  std::vector<cv::Mat> out;
  sim::RenderTruth truth;
  for (int i = 0; i < n; ++i) {
    cv::Mat img;
    r.render(sim::cameraFromVehicle(makeT_world_body({1.5 + 0.05 * i, 0.02 * i, 0.8}, 0, 0, kPi)),
             i, &img, &truth);
    out.push_back(img);
  }
  return out;
}

int runFound(const std::string& source, int max_ticks) {
  auto c = loadAgentConfig(defaultConfigPath(),
                           {"camera.source=" + source, "vehicle=none", "agent.clock=lockstep"});
  EXPECT_TRUE(c.ok()) << c.error();
  auto rt = AgentRuntime::create(c.value());
  EXPECT_TRUE(rt.ok()) << rt.error();
  int found = 0, ticks = 0;
  while (ticks < max_ticks && rt.value()->step(true)) {
    // Recorded footage runs on its own time base: frame k at k / 60 s, whenever it is read.
    EXPECT_EQ(rt.value()->agent().last().exposure_time_us,
              static_cast<std::uint64_t>(std::llround(ticks * 1e6 / 60.0)))
        << source << " frame " << ticks;
    ++ticks;
    found += rt.value()->agent().last().pose_found;
  }
  EXPECT_LT(ticks, max_ticks);  // the source ended
  std::printf("%s: %d frames, %d with a pose\n", source.c_str(), ticks, found);
  return found;
}

TEST(CameraSources, ImageDirectoryOfRawBayerFrames) {
  const fs::path dir = fs::temp_directory_path() / "pingpose_images_source";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto frames = renderFrames(PixelFormat::kRggb, 5);
  for (int i = 0; i < 5; ++i)
    cv::imwrite((dir / ("frame_" + std::to_string(i) + ".png")).string(), frames[i]);
  std::ofstream(dir / "zz_not_an_image.png") << "garbage";  // skipped, not fatal
  EXPECT_EQ(runFound("images:" + dir.string(), 100), 5);
}

TEST(CameraSources, VideoFile) {
  const fs::path file = fs::temp_directory_path() / "pingpose_source.avi";
  fs::remove(file);
  cv::VideoWriter w(file.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 60,
                    cv::Size(640, 480));
  if (!w.isOpened()) GTEST_SKIP() << "OpenCV has no video writer backend here";
  w.set(cv::VIDEOWRITER_PROP_QUALITY, 95);
  for (const auto& f : renderFrames(PixelFormat::kBgr, 8)) w.write(f);
  w.release();
  // Motion-JPEG halves the colour resolution, which costs some frames; most are found.
  EXPECT_GE(runFound("video:" + file.string(), 100), 4);
}

TEST(CameraSources, MissingSourcesFailWithAMessage) {
  auto c = loadAgentConfig(defaultConfigPath(),
                           {"camera.source=images:/nonexistent/dir", "vehicle=none"});
  ASSERT_TRUE(c.ok()) << c.error();
  auto rt = AgentRuntime::create(c.value());
  ASSERT_FALSE(rt.ok());
  EXPECT_NE(rt.error().find("/nonexistent/dir"), std::string::npos) << rt.error();
  auto sim_vehicle = loadAgentConfig(defaultConfigPath(), {"camera.source=video:x.avi"});
  ASSERT_FALSE(sim_vehicle.ok());
  EXPECT_NE(sim_vehicle.error().find("vehicle"), std::string::npos) << sim_vehicle.error();
}

}  // namespace
}  // namespace pingpose::agent
