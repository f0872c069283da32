// The agent on recorded footage: an image directory and a video file as camera sources,
// estimate only (vehicle: none).
#include <gtest/gtest.h>

#include <unistd.h>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "pingpose/agent/camera_sources.hpp"
#include "pingpose/agent/null_vehicle.hpp"
#include "pingpose/agent/runtime.hpp"
#include "pingpose/agent/telemetry.hpp"
#include "pingpose/agent/threaded_camera.hpp"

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

int runFound(const std::string& source, int max_ticks, std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.end(),
                   {"camera.source=" + source, "vehicle=none", "agent.clock=lockstep"});
  auto c = loadAgentConfig(defaultConfigPath(), overrides);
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
  // Motion-JPEG halves the colour resolution, which costs some frames; most are found with
  // the confidence model's settings for compressed footage (docs/config.md).
  EXPECT_GE(runFound("video:" + file.string(), 100,
                     {"estimator.selection.centre_noise_px=0.15",
                      "estimator.selection.radius_noise=0.3"}),
            4);
}

// OpenCV's GStreamer back end (Debian's OpenCV has it; videotestsrc, rawvideoparse and appsink
// are in gstreamer1.0-plugins-base): single-channel frames are raw Bayer in the given order.
TEST(CameraSources, GStreamerVideoTestSource) {
  LockstepClock clock;
  CameraSection section;
  section.source =
      "gstreamer:videotestsrc num-buffers=6 ! video/x-raw,format=GRAY8,width=320,height=240 ! "
      "appsink";
  section.format = PixelFormat::kBggr;
  auto cam = makeCameraSource(section, &clock);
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
  // A live source, read on its own thread: every frame is either taken and found or counted
  // as dropped (the pipeline is not paced, so the loop may be slower than it).
  int fresh = 0, found = 0;
  for (int ticks = 0; ticks < 200 && rt.value()->step(true); ++ticks) {
    const TickRecord& r = rt.value()->agent().last();
    if (r.estimator_reason == std::string(kCameraStalledReason)) continue;
    ++fresh;
    found += r.pose_found;
  }
  fs::remove(raw);
  EXPECT_EQ(fresh + rt.value()->agent().last().camera.dropped, 5u);
  EXPECT_EQ(found, fresh);
  EXPECT_GE(fresh, 1);
}

// A live camera that delivers a frame only when the test allows one, and otherwise blocks in
// grab() as a stalled device does.
class GatedCamera final : public CameraSource {
 public:
  GatedCamera() : image_(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)) {}
  bool grab(CameraFrame* f) override {
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait(lock, [this] { return allowed_ > 0 || closed_; });
    if (allowed_ == 0) return false;
    --allowed_;
    f->image = image_;
    f->format = PixelFormat::kBgr;
    f->sequence = sequence_++;
    return true;
  }
  std::string describe() const override { return "gated test camera"; }
  void allow(int n) {
    std::lock_guard<std::mutex> lock(m_);
    allowed_ += n;
    cv_.notify_all();
  }
  void close() {
    std::lock_guard<std::mutex> lock(m_);
    closed_ = true;
    cv_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  int allowed_ = 0;
  bool closed_ = false;
  cv::Mat image_;
  std::uint64_t sequence_ = 0;
};

// The control loop never blocks on a stalled camera: the tick runs without a frame after the
// stall timeout, the state estimate and flight manager run on, and the stall, the resume and
// the dropped frames reach telemetry as events with their counts.
TEST(CameraSources, AStalledCameraIsAnEventAndNeverBlocksTheLoop) {
  auto config = loadAgentConfig(defaultConfigPath(), {"vehicle=none", "agent.clock=realtime"});
  ASSERT_TRUE(config.ok()) << config.error();
  auto gated = std::make_unique<GatedCamera>();
  GatedCamera* gate = gated.get();
  ThreadedCamera camera(std::move(gated), 60.0, 0.02);
  NullVehicle vehicle;
  RealtimeClock clock;
  Agent agent(config.value(), &camera, &vehicle, &clock);
  TelemetryBuilder telemetry(&agent, nullptr, 0.0, 160, 120, 80);
  std::string events;
  auto tick = [&] {
    EXPECT_TRUE(agent.tick(true));
    for (const auto& e : telemetry.build(agent.last()).events) events += e.text + "\n";
    return agent.last();
  };

  gate->allow(1);
  // The first frame: it may come after the timeout, so the tick is repeated until it does.
  TickRecord r;
  for (int i = 0; i < 100 && agent.last().camera.frames == 0; ++i) r = tick();
  ASSERT_EQ(r.camera.frames, 1u);

  const auto t0 = std::chrono::steady_clock::now();
  r = tick();  // no frame allowed: a stall
  const double stalled_tick_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(std::string(r.estimator_reason), kCameraStalledReason);
  EXPECT_FALSE(r.pose_found);
  EXPECT_TRUE(r.camera.stalled);
  EXPECT_EQ(r.camera.stalls, 1u);
  EXPECT_LT(stalled_tick_s, 5.0);  // returned: bounded by the 20 ms stall timeout, not the camera
  r = tick();
  EXPECT_EQ(r.camera.stalls, 1u);  // one stall, however many ticks it lasts
  EXPECT_NE(events.find("camera stalled: no frame (stall 1, 1 frames so far)"), std::string::npos)
      << events;

  // Three frames at once: the loop takes the newest there is at each tick; the ones replaced
  // before it came are counted as dropped.
  gate->allow(3);
  for (int i = 0; i < 100 && (r.camera.stalled || r.camera.frames < 4); ++i) r = tick();
  EXPECT_FALSE(r.camera.stalled);
  EXPECT_EQ(r.camera.frames, 4u);
  EXPECT_NE(events.find("camera resumed"), std::string::npos) << events;
  gate->close();
}

// No camera on the test machine: the mapping of the manual controls to VideoCapture
// properties, and the configuration's rules.
TEST(CameraSources, V4l2ControlsMapToVideoCaptureProperties) {
  CameraSection c;
  EXPECT_TRUE(v4l2Properties(c).empty());  // all 0: the camera's own settings
  c.exposure_us = 2000;
  c.gain = 8;
  c.white_balance_k = 4500;
  const auto p = v4l2Properties(c);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0].id, cv::CAP_PROP_AUTO_EXPOSURE);
  EXPECT_EQ(p[0].value, 1.0);  // V4L2_EXPOSURE_MANUAL
  EXPECT_EQ(p[1].id, cv::CAP_PROP_EXPOSURE);
  EXPECT_EQ(p[1].value, 20.0);  // V4L2's exposure_absolute counts 100 us
  EXPECT_EQ(p[2].id, cv::CAP_PROP_GAIN);
  EXPECT_EQ(p[2].value, 8.0);
  EXPECT_EQ(p[3].id, cv::CAP_PROP_AUTO_WB);
  EXPECT_EQ(p[3].value, 0.0);
  EXPECT_EQ(p[4].id, cv::CAP_PROP_WB_TEMPERATURE);
  EXPECT_EQ(p[4].value, 4500.0);
  EXPECT_STREQ(p[4].key, "white_balance_k");

  auto ok = loadAgentConfig(defaultConfigPath(), {"camera.source=v4l2:/dev/video0", "vehicle=none",
                                                  "camera.exposure_us=2000"});
  EXPECT_TRUE(ok.ok()) << ok.error();
  auto not_v4l2 = loadAgentConfig(defaultConfigPath(),
                                  {"camera.source=images:/tmp", "vehicle=none", "camera.gain=4"});
  ASSERT_FALSE(not_v4l2.ok());
  EXPECT_NE(not_v4l2.error().find("camera.gain: only for v4l2 sources"), std::string::npos)
      << not_v4l2.error();
  auto negative = loadAgentConfig(defaultConfigPath(), {"camera.exposure_us=-5"});
  ASSERT_FALSE(negative.ok());
  EXPECT_NE(negative.error().find("camera.exposure_us"), std::string::npos) << negative.error();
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
