#include "pingpose/agent/threaded_camera.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace pingpose::agent {

ThreadedCamera::ThreadedCamera(std::unique_ptr<CameraSource> camera, double rate_hz,
                               double stall_timeout_s)
    : camera_(std::move(camera)),
      period_s_(1.0 / rate_hz),
      stall_timeout_(std::chrono::nanoseconds(static_cast<std::int64_t>(stall_timeout_s * 1e9))),
      thread_([this] { run(); }) {
  assert(rate_hz > 0.0 && stall_timeout_s > 0.0);
}

ThreadedCamera::~ThreadedCamera() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  // A camera blocked inside its own grab() is waited for: the source's read returns at its
  // next frame or error (a device that never returns keeps the process from exiting).
  thread_.join();
}

void ThreadedCamera::run() {
  CameraFrame back;
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
    }
    const bool ok = camera_->grab(&back);
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    if (!ok) {
      ended_ = true;
      error_ = camera_->lastError();
      cv_.notify_all();
      return;
    }
    ++health_.frames;
    if (have_arrival_) {
      const double gap_s = std::chrono::duration<double>(now - last_arrival_).count();
      health_.longest_gap_s = std::max(health_.longest_gap_s, gap_s);
      if (gap_s > 1.5 * period_s_)
        health_.dropped += static_cast<std::uint64_t>(std::lround(gap_s / period_s_)) - 1;
    }
    last_arrival_ = now;
    have_arrival_ = true;
    if (have_latest_) ++health_.dropped;  // replaced before the loop took it
    // A copy: sources reuse their image buffer for the next frame. latest_'s buffer is the
    // one the loop handed back at its last grab(), which it no longer reads.
    back.image.copyTo(latest_.image);
    latest_.format = back.format;
    latest_.exposure_time_us = back.exposure_time_us;
    latest_.sequence = back.sequence;
    have_latest_ = true;
    cv_.notify_all();
  }
}

bool ThreadedCamera::grab(CameraFrame* frame) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, stall_timeout_, [this] { return have_latest_ || ended_; });
  if (have_latest_) {
    std::swap(*frame, latest_);
    frame->stalled = false;
    have_latest_ = false;
    health_.stalled = false;
    return true;
  }
  if (ended_) return false;
  frame->stalled = true;
  if (!health_.stalled) ++health_.stalls;
  health_.stalled = true;
  return true;
}

std::string ThreadedCamera::lastError() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

std::string ThreadedCamera::describe() const {
  return camera_->describe() + " (own thread)";
}

CameraHealth ThreadedCamera::health() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return health_;
}

}  // namespace pingpose::agent
