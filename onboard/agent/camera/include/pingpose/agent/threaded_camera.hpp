#pragma once
// A live camera read on a thread of its own, so that a camera that stalls never blocks the
// control loop: the loop waits for a frame at most the stall timeout, then runs its tick
// without one (CameraFrame::stalled), and the source counts frames, drops and stalls
// (CameraHealth) for telemetry.
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "pingpose/agent/interfaces.hpp"

namespace pingpose::agent {

// The agent's stall timeout, in frame periods: three missing frames are a stall.
inline constexpr double kStallTimeoutFrames = 3.0;

class ThreadedCamera final : public CameraSource {
 public:
  // camera: a live source (not pacedByClock()), read only by the capture thread from here on.
  // rate_hz: the camera's frame rate, for the drop count; stall_timeout_s: how long grab()
  // waits for a frame before it reports a stall (> 0).
  ThreadedCamera(std::unique_ptr<CameraSource> camera, double rate_hz, double stall_timeout_s);
  ~ThreadedCamera() override;
  ThreadedCamera(const ThreadedCamera&) = delete;
  ThreadedCamera& operator=(const ThreadedCamera&) = delete;

  // The newest frame not yet taken, waiting for one at most the stall timeout; then
  // frame->stalled is set and the frame's image left as it was. false: the camera ended
  // (lastError()) and every frame was taken.
  bool grab(CameraFrame* frame) override;
  std::string lastError() const override;
  std::string describe() const override;
  CameraHealth health() const override;

 private:
  void run();

  std::unique_ptr<CameraSource> camera_;
  double period_s_;
  std::chrono::nanoseconds stall_timeout_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  CameraFrame latest_;  // the newest frame, guarded
  bool have_latest_ = false;
  bool ended_ = false;
  bool stop_ = false;
  std::string error_;
  CameraHealth health_;
  std::chrono::steady_clock::time_point last_arrival_{};
  bool have_arrival_ = false;
  std::thread thread_;  // last: starts after everything above is built
};

}  // namespace pingpose::agent
