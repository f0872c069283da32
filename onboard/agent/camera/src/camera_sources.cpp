#include "pingpose/agent/camera_sources.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

namespace pingpose::agent {

namespace {

class VideoCaptureSource final : public CameraSource {
 public:
  VideoCaptureSource(std::string spec, PixelFormat bayer, const Clock* clock, double rate_hz)
      : spec_(std::move(spec)),
        bayer_(bayer),
        clock_(clock),
        rate_hz_(rate_hz),
        file_(spec_.rfind("video:", 0) == 0) {}
  // A video file is recorded footage like an image sequence: no clock of its own.
  bool pacedByClock() const override { return file_; }
  // Empty when opened and every property was taken, else the error.
  std::optional<std::string> open(const std::vector<CaptureProperty>& properties) {
    bool ok = false;
    if (spec_.rfind("v4l2:", 0) == 0) {
      const std::string dev = spec_.substr(5);
      ok = capture_.open(dev, cv::CAP_V4L2);
    } else if (spec_.rfind("gstreamer:", 0) == 0) {
      ok = capture_.open(spec_.substr(10), cv::CAP_GSTREAMER);
    } else if (spec_.rfind("video:", 0) == 0) {
      ok = capture_.open(spec_.substr(6));
    }
    if (!ok) return "camera.source: cannot open '" + spec_ + "'";
    for (const CaptureProperty& p : properties)
      if (!capture_.set(p.id, p.value))
        return std::string("camera.") + p.key + ": '" + spec_ + "' refused the setting " +
               std::to_string(p.value) + " (0 leaves the camera's own)";
    return std::nullopt;
  }
  bool grab(CameraFrame* frame) override {
    if (!capture_.read(image_) || image_.empty()) {
      error_ = "end of stream or read error on '" + spec_ + "'";
      return false;
    }
    if (image_.channels() == 4) cv::cvtColor(image_, image_, cv::COLOR_BGRA2BGR);
    frame->format = image_.channels() == 1 ? bayer_ : PixelFormat::kBgr;
    frame->image = image_;
    // VideoCapture gives no reliable exposure stamp across back ends: a live camera's frame
    // is stamped at arrival, a file's k-th frame at k / rate.
    frame->exposure_time_us = file_ ? frameTimeUs(sequence_, rate_hz_) : clock_->nowUs();
    frame->sequence = sequence_++;
    return true;
  }
  std::string lastError() const override { return error_; }
  std::string describe() const override { return "OpenCV VideoCapture " + spec_; }

 private:
  std::string spec_;
  PixelFormat bayer_;
  const Clock* clock_;
  double rate_hz_;
  bool file_;
  cv::VideoCapture capture_;
  cv::Mat image_;
  std::string error_;
  std::uint64_t sequence_ = 0;
};

class ImageSequenceSource final : public CameraSource {
 public:
  ImageSequenceSource(std::vector<std::string> files, PixelFormat bayer, std::string dir,
                      double rate_hz)
      : files_(std::move(files)), bayer_(bayer), dir_(std::move(dir)), rate_hz_(rate_hz) {}
  bool pacedByClock() const override { return true; }
  bool grab(CameraFrame* frame) override {
    while (next_ < files_.size()) {
      const std::string& f = files_[next_++];
      image_ = cv::imread(f, cv::IMREAD_UNCHANGED);
      if (image_.empty() || image_.depth() != CV_8U) {
        error_ = f + ": unreadable or not an 8-bit image (skipped)";
        continue;
      }
      if (image_.channels() == 4) cv::cvtColor(image_, image_, cv::COLOR_BGRA2BGR);
      frame->format = image_.channels() == 1 ? bayer_ : PixelFormat::kBgr;
      frame->image = image_;
      frame->exposure_time_us = frameTimeUs(sequence_, rate_hz_);
      frame->sequence = sequence_++;
      return true;
    }
    if (error_.empty()) error_ = "end of image sequence";
    return false;
  }
  std::string lastError() const override { return error_; }
  std::string describe() const override {
    return "image sequence " + dir_ + " (" + std::to_string(files_.size()) + " files)";
  }

 private:
  std::vector<std::string> files_;
  PixelFormat bayer_;
  std::string dir_;
  double rate_hz_;
  std::size_t next_ = 0;
  cv::Mat image_;
  std::string error_;
  std::uint64_t sequence_ = 0;
};

}  // namespace

Result<std::unique_ptr<CameraSource>> makeVideoCaptureSource(
    const std::string& spec, PixelFormat bayer, const Clock* clock, double rate_hz,
    const std::vector<CaptureProperty>& properties) {
  using R = Result<std::unique_ptr<CameraSource>>;
  auto s = std::make_unique<VideoCaptureSource>(spec, bayer, clock, rate_hz);
  if (auto e = s->open(properties)) return R::failure(*e);
  return R(std::move(s));
}

std::vector<CaptureProperty> v4l2Properties(const CameraSection& c) {
  std::vector<CaptureProperty> p;
  if (c.exposure_us > 0.0) {
    p.push_back({cv::CAP_PROP_AUTO_EXPOSURE, 1.0, "exposure_us"});  // V4L2_EXPOSURE_MANUAL
    p.push_back({cv::CAP_PROP_EXPOSURE, c.exposure_us / 100.0, "exposure_us"});
  }
  if (c.gain > 0.0) p.push_back({cv::CAP_PROP_GAIN, c.gain, "gain"});
  if (c.white_balance_k > 0.0) {
    p.push_back({cv::CAP_PROP_AUTO_WB, 0.0, "white_balance_k"});
    p.push_back({cv::CAP_PROP_WB_TEMPERATURE, c.white_balance_k, "white_balance_k"});
  }
  return p;
}

Result<std::unique_ptr<CameraSource>> makeCameraSource(const CameraSection& c, const Clock* clock) {
  if (c.source.rfind("images:", 0) == 0)
    return makeImageSequenceSource(c.source.substr(7), c.format, c.rate_hz);
  const bool v4l2 = c.source.rfind("v4l2:", 0) == 0;
  return makeVideoCaptureSource(c.source, c.format, clock, c.rate_hz,
                                v4l2 ? v4l2Properties(c) : std::vector<CaptureProperty>{});
}

Result<std::unique_ptr<CameraSource>> makeImageSequenceSource(const std::string& dir,
                                                              PixelFormat bayer, double rate_hz) {
  using R = Result<std::unique_ptr<CameraSource>>;
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return R::failure("camera.source: images:" + dir + " is not a directory");
  }
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".pgm" ||
        ext == ".ppm" || ext == ".tif" || ext == ".tiff")
      files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    return R::failure("camera.source: no image files in " + dir);
  }
  return R(std::make_unique<ImageSequenceSource>(std::move(files), bayer, dir, rate_hz));
}

}  // namespace pingpose::agent
