// pingpose-calibrate-colour: fits the detector's colour thresholds to a camera's balls from a
// few frames that show the pattern (onboard/colour_calib), writes them into a configuration
// file the agent reads (estimator.detector.colour), and saves what they accept with the
// found balls as images. docs/colour-calibration.md describes it.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "frame_file.hpp"
#include "pingpose/agent/config.hpp"
#include "pingpose/colour_calib/colour_calibration.hpp"
#include "pingpose/common/yaml_io.hpp"

namespace {

constexpr const char* kUsage =
    "usage: pingpose-calibrate-colour --out FILE [--config FILE] [--set KEY=VALUE]...\n"
    "                                 [--bayer rggb|bggr|grbg|gbrg] [--overlay DIR] IMAGE...\n"
    "  IMAGE     frames that show the pattern (PNG, JPEG...; single-channel = raw Bayer)\n"
    "  --out     configuration file to write estimator.detector.colour into: an existing\n"
    "            file keeps its other keys (its comments are not kept), a new one gets\n"
    "            only that section\n"
    "  --config/--set  the agent configuration the frames go with: camera calibration,\n"
    "            pattern, estimator settings, camera.format for raw frames\n"
    "  --bayer   Bayer order of single-channel frames (default: camera.format)\n"
    "  --overlay DIR  save DIR/NAME-colour.png: the accepted colours and the found balls\n";

int usageError(const std::string& msg) {
  return pingpose::tools::usageError("pingpose-calibrate-colour", kUsage, msg);
}

int fail(const std::string& msg) {
  std::cerr << "pingpose-calibrate-colour: " << msg << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pingpose;
  std::string out_path, config_path, overlay_dir;
  std::vector<std::string> overrides, images;
  std::optional<PixelFormat> bayer;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](std::string* out) { return pingpose::tools::nextArg(argc, argv, &i, out); };
    std::string v;
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--out") {
      if (!next(&out_path)) return usageError("--out needs a file");
    } else if (a == "--config") {
      if (!next(&config_path)) return usageError("--config needs a file");
    } else if (a == "--set") {
      if (!next(&v)) return usageError("--set needs KEY=VALUE");
      overrides.push_back(v);
    } else if (a == "--bayer") {
      if (!next(&v)) return usageError("--bayer needs an order");
      const auto f = parsePixelFormat(v);
      if (!f || !isBayer(*f)) return usageError("--bayer: unknown order '" + v + "'");
      bayer = *f;
    } else if (a == "--overlay") {
      if (!next(&overlay_dir)) return usageError("--overlay needs a directory");
    } else if (!a.empty() && a[0] == '-') {
      return usageError("unknown option " + a);
    } else {
      images.push_back(a);
    }
  }
  if (out_path.empty()) return usageError("--out is required");
  if (images.empty()) return usageError("no IMAGE given");
  auto config = agent::loadAgentConfig(config_path, overrides);
  if (!config) return usageError(config.error());
  const PixelFormat raw_format = bayer.value_or(config->camera.format);

  std::vector<cv::Mat> mats;
  std::vector<ImageView> views;
  for (const std::string& path : images) {
    cv::Mat img;
    if (const std::string problem = tools::readFrameFile(path, &config->camera_model, &img);
        !problem.empty())
      return fail(path + ": " + problem);
    mats.push_back(img);
  }
  for (const cv::Mat& m : mats)
    views.push_back({m.data, m.cols, m.rows, static_cast<int>(m.step[0]),
                     m.channels() == 1 ? raw_format : PixelFormat::kBgr});

  const auto cal = colour_calib::calibrateColour(views, config->camera_model, config->pattern,
                                                 config->estimator);
  if (!cal) return fail(cal.error());
  const ColourThresholds& t = cal->thresholds;

  for (std::size_t i = 0; i < images.size(); ++i) {
    const colour_calib::FrameFinding& f = cal->frames[i];
    std::printf("%s: %s\n", images[i].c_str(),
                !f.found        ? (std::string("pattern not found (") + f.reason + ")").c_str()
                : f.found_after ? "pattern found, and with the fitted thresholds"
                                : "pattern found, but NOT with the fitted thresholds");
    if (!overlay_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(overlay_dir, ec);
      const std::string name =
          overlay_dir + "/" + std::filesystem::path(images[i]).stem().string() + "-colour.png";
      if (!cv::imwrite(name,
                       colour_calib::calibrationOverlay(views[i], config->camera_model, t, f)))
        return fail(name + ": cannot write");
    }
  }
  std::printf(
      "fitted: hue %.1f..%.1f deg, saturation >= %.3f, value >= %.3f (margins x%.2f; %d of %d "
      "frames found, %d after fitting; %ld ball pixels; background accepted %.2f %% against "
      "%.2f %% by the loose search)\n",
      t.hue_min_deg, t.hue_max_deg, t.min_saturation, t.min_value, cal->margin_scale,
      cal->frames_found, static_cast<int>(images.size()), cal->frames_found_after, cal->ball_pixels,
      100.0 * cal->background_acceptance, 100.0 * cal->loose_background_acceptance);

  // Into the configuration file: an existing one keeps its other keys.
  YAML::Node root;
  if (std::filesystem::exists(out_path)) {
    auto loaded = loadYamlFile(out_path);
    if (!loaded) return fail(loaded.error());
    root = loaded.value();
    if (!root.IsMap() && !root.IsNull()) return fail(out_path + ": not a YAML mapping");
  }
  YAML::Node colour = root["estimator"]["detector"]["colour"];
  colour["hue_min_deg"] = t.hue_min_deg;
  colour["hue_max_deg"] = t.hue_max_deg;
  colour["min_saturation"] = t.min_saturation;
  colour["min_value"] = t.min_value;
  {
    std::ofstream out(out_path);
    out << "# estimator.detector.colour fitted by pingpose-calibrate-colour from " << images.size()
        << " frame(s)\n"
        << YAML::Dump(root) << "\n";
    if (!out) return fail(out_path + ": cannot write");
  }
  // What was written must be a configuration the agent takes.
  if (auto check = agent::loadAgentConfig(out_path); !check)
    return fail("wrote " + out_path + ", but it does not load: " + check.error());
  std::printf("wrote %s\n", out_path.c_str());
  return cal->frames_found_after == cal->frames_found ? 0 : 1;
}
