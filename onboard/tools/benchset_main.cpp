// pingpose-benchset: makes the benchmark set of ordinary images (the pattern in front of real
// photographs, under a real camera's conditions; photographs without a pattern) from a seed,
// runs the estimator on it and prints the per-condition table of docs/benchmarks.md. With
// --write DIR it also saves the frames and their truth, to try other tools on them.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "pingpose/agent/config.hpp"
#include "pingpose/eval/benchset.hpp"

namespace {

constexpr const char* kUsage =
    "usage: pingpose-benchset [--seed N] [--frames N] [--conditions NAME,NAME...]\n"
    "                         [--photo FILE]... [--config FILE] [--set KEY=VALUE]...\n"
    "                         [--write DIR] [--list]\n"
    "  --frames      frames per condition (default 200)\n"
    "  --photo       a photograph for the backgrounds (repeatable; default: opencv-doc's)\n"
    "  --config/--set  the estimator's configuration, as pingpose-agent reads it\n"
    "                (estimator.*; the camera and pattern are each condition's own)\n"
    "  --write DIR   also save every frame as DIR/CONDITION/NNNN.png and DIR/truth.csv\n";

int usageError(const std::string& msg) {
  return pingpose::tools::usageError("pingpose-benchset", kUsage, msg);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pingpose;
  long long seed = 1, frames = 200;
  std::vector<std::string> wanted, photo_paths, overrides;
  std::string config_path, write_dir;
  bool list = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](std::string* out) { return pingpose::tools::nextArg(argc, argv, &i, out); };
    std::string v;
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--seed") {
      if (!next(&v) || !pingpose::tools::parseInt(v, 0, (1LL << 62), &seed))
        return usageError("--seed needs a non-negative integer");
    } else if (a == "--frames") {
      if (!next(&v) || !pingpose::tools::parseInt(v, 1, 1000000, &frames))
        return usageError("--frames needs an integer in 1..1000000");
    } else if (a == "--conditions") {
      if (!next(&v)) return usageError("--conditions needs a list");
      std::stringstream ss(v);
      for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) wanted.push_back(item);
    } else if (a == "--photo") {
      if (!next(&v)) return usageError("--photo needs a file");
      photo_paths.push_back(v);
    } else if (a == "--config") {
      if (!next(&config_path)) return usageError("--config needs a file");
    } else if (a == "--set") {
      if (!next(&v)) return usageError("--set needs KEY=VALUE");
      overrides.push_back(v);
    } else if (a == "--write") {
      if (!next(&write_dir)) return usageError("--write needs a directory");
    } else if (a == "--list") {
      list = true;
    } else {
      return usageError("unknown argument " + a);
    }
  }

  std::vector<eval::BenchCondition> conditions = eval::standardConditions();
  if (list) {
    for (const auto& c : conditions) std::cout << c.name << "\t" << c.description << "\n";
    return 0;
  }
  if (!wanted.empty()) {
    std::vector<eval::BenchCondition> chosen;
    for (const std::string& w : wanted) {
      auto it = std::find_if(conditions.begin(), conditions.end(),
                             [&](const eval::BenchCondition& c) { return c.name == w; });
      if (it == conditions.end())
        return usageError("--conditions: unknown condition '" + w + "' (see --list)");
      chosen.push_back(*it);
    }
    conditions = chosen;
  }
  auto config = agent::loadAgentConfig(config_path, overrides);
  if (!config) {
    std::cerr << "pingpose-benchset: " << config.error() << "\n";
    return 2;
  }
  auto photos = eval::loadPhotos(photo_paths.empty() ? eval::defaultPhotoPaths() : photo_paths);
  if (!photos) {
    std::cerr << "pingpose-benchset: " << photos.error() << "\n";
    return 2;
  }
  eval::BenchSet set(photos.value(), static_cast<std::uint64_t>(seed));

  if (!write_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(write_dir, ec);
    std::ofstream truth(write_dir + "/truth.csv");
    if (ec || !truth) {
      std::cerr << "pingpose-benchset: " << write_dir << ": cannot create the directory\n";
      return 2;
    }
    truth << "file,format,has_pattern,distance_m,photo,t_x,t_y,t_z,q_w,q_x,q_y,q_z\n";
    for (const auto& c : conditions) {
      std::filesystem::create_directories(write_dir + "/" + c.name, ec);
      for (int i = 0; i < frames; ++i) {
        const eval::BenchFrame f = set.frame(c, i);
        char name[64];
        std::snprintf(name, sizeof name, "%04d.png", i);
        const std::string rel = c.name + "/" + name;
        if (!cv::imwrite(write_dir + "/" + rel, f.image)) {
          std::cerr << "pingpose-benchset: " << write_dir << "/" << rel << ": cannot write\n";
          return 2;
        }
        // T_camera_pattern: the pattern's pose in the camera frame (docs/frames.md).
        const Eigen::Vector3d t = f.T_camera_pattern.translation();
        const Eigen::Quaterniond q(f.T_camera_pattern.linear());
        char row[512];
        std::snprintf(row, sizeof row, "%s,%s,%d,%.4f,%s,%.6f,%.6f,%.6f,%.8f,%.8f,%.8f,%.8f\n",
                      rel.c_str(), std::string(pixelFormatName(f.format)).c_str(),
                      f.has_pattern ? 1 : 0, f.distance_m, f.photo.c_str(), t.x(), t.y(), t.z(),
                      q.w(), q.x(), q.y(), q.z());
        truth << row;
      }
    }
  }

  std::cout << "seed " << seed << ", " << frames << " frames per condition, " << set.photos().size()
            << " photographs\n\n"
            << eval::reportMarkdownHeader();
  for (const auto& c : conditions) {
    const eval::ConditionReport r =
        eval::runCondition(&set, c, config->estimator, static_cast<int>(frames));
    std::cout << eval::reportMarkdownRow(r);
    std::cout.flush();
    if (!r.reasons.empty()) {
      std::cerr << c.name << ": not found:";
      for (const auto& [reason, n] : r.reasons) std::cerr << " " << n << " '" << reason << "'";
      std::cerr << "\n";
    }
  }
  return 0;
}
