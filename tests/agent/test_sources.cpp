// The agent on recorded footage: an image directory and a video file as camera sources,
// estimate only (vehicle: none).
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "pingpose/agent/camera_sources.hpp"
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

// OpenCV's GStreamer back end (Debian's OpenCV has it; videotestsrc, rawvideoparse and appsink
// are in gstreamer1.0-plugins-base): single-channel frames are raw Bayer in the given order.
TEST(CameraSources, GStreamerVideoTestSource) {
  LockstepClock clock;
  auto cam = makeCameraSource(
      "gstreamer:videotestsrc num-buffers=6 ! video/x-raw,format=GRAY8,width=320,height=240 ! "
      "appsink",
      PixelFormat::kBggr, &clock, 60.0);
  ASSERT_TRUE(cam.ok()) << cam.error();
  CameraFrame f;
  int n = 0;
  while (cam.value()->grab(&f)) {
    EXPECT_EQ(f.image.cols, 320);
    EXPECT_EQ(f.image.rows, 240);
    EXPECT_EQ(f.image.channels(), 1);
    EXPECT_EQ(f.format, PixelFormat::kBggr);
    EXPECT_EQ(f.sequence, static_cast<std::uint64_t>(n));
    ++n;
  }
  EXPECT_EQ(n, 6);
  EXPECT_NE(cam.value()->lastError().find("end of stream"), std::string::npos);
}

// The renderer's raw Bayer frames through a GStreamer pipeline into the agent: the estimator
// finds the pattern in every one.
TEST(CameraSources, RenderedBayerFramesThroughGStreamer) {
  const fs::path raw =
      fs::temp_directory_path() / ("pingpose_gst_" + std::to_string(::getpid()) + ".raw");
  {
    std::ofstream out(raw, std::ios::binary);
    for (const auto& f : renderFrames(PixelFormat::kRggb, 5))
      out.write(reinterpret_cast<const char*>(f.data), static_cast<std::streamsize>(f.total()));
  }
  const std::string source = "gstreamer:filesrc location=" + raw.string() +
                             " ! rawvideoparse width=640 height=480 format=gray8 framerate=60/1 "
                             "! appsink";
  auto c = loadAgentConfig(defaultConfigPath(), {"camera.source=" + source, "camera.format=rggb",
                                                 "vehicle=none", "agent.clock=lockstep"});
  ASSERT_TRUE(c.ok()) << c.error();
  auto rt = AgentRuntime::create(c.value());
  ASSERT_TRUE(rt.ok()) << rt.error();
  int ticks = 0, found = 0;
  while (ticks < 20 && rt.value()->step(true)) {
    ++ticks;
    found += rt.value()->agent().last().pose_found;
  }
  fs::remove(raw);
  EXPECT_EQ(ticks, 5);
  EXPECT_EQ(found, 5);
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
