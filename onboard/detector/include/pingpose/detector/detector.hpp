#pragma once
// Orange table-tennis-ball detector (paper section 3.1): colour lookup table on the raw
// image, 4x4 grid scan, flood fill, size/aspect filters, Randomized Hough Transform circle
// test, the four largest circular regions, and a sub-pixel centre corrected for the
// perspective offset of a sphere's image.
//
// Pixel coordinates follow docs/frames.md: (0, 0) is the centre of the top-left pixel.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/image.hpp"
#include "pingpose/detector/detail/colour_table.hpp"

namespace pingpose {
namespace detector_detail {
struct ColourSampler;
}

// HSV thresholds of the marker colour. Hue in degrees; the range may start below 0 to wrap
// around red (e.g. -10..30). Saturation and value in [0, 1] (value = max(R,G,B) / 255).
struct ColourThresholds {
  double hue_min_deg = 6.0;
  double hue_max_deg = 40.0;
  double min_saturation = 0.6;
  double min_value = 0.18;
  // Empty when valid; otherwise a message naming the key (detector.colour.*).
  std::optional<std::string> validate() const;
};

enum class CentreMethod { kBoundingBox, kSubpixel };

struct DetectorConfig {
  int grid_step_px = 4;  // the paper's 4x4 grid: balls are assumed >= 3 px in radius
  // Raw Bayer, step 4, on a CPU with a SIMD target (SSSE3 or better, NEON, SVE): pre-test
  // a whole grid row against conservative bounds of the colour table before the exact
  // per-point test. Same result either way.
  bool vector_scan = true;
  ColourThresholds colour;
  int min_region_pixels = 20;  // a disc of r 2.5 px: below, any blob passes the circle test
  int max_region_pixels = 20000;
  int min_bbox_px = 5;                   // both bbox sides at least this (radius 3 px -> 5..7)
  double max_aspect_ratio = 1.6;         // bbox long side / short side
  int rht_iterations = 48;               // triples drawn per region
  double rht_tolerance_px = 1.0;         // accumulator cell and support band half-width...
  double rht_relative_tolerance = 0.08;  // ...or this fraction of the radius if larger: a
                                         // near ball far off-axis images as an ellipse
  double min_circle_support = 0.7;       // fraction of contour pixels near the best circle
  // Disc test after the circle test: pixel count / (pi (r + 0.5)^2) of the fitted circle...
  double min_disc_area_ratio = 0.8;
  double max_disc_area_ratio = 1.25;
  double max_bbox_fill = 0.9;  // ...and pixel count / bbox area (a disc pi/4, a square 1)
  CentreMethod centre_method = CentreMethod::kSubpixel;
  // Colour regions examined per frame; the scan stops there. 0: no limit (as many as the
  // grid has points, each region being filled from one).
  int max_regions = 0;
  std::uint64_t seed = 1;  // RHT sampling; reseeded per frame, so results repeat
  // Empty when valid; otherwise a message naming the key, e.g. "detector.grid_step".
  std::optional<std::string> validate() const;
};

struct MarkerBlob {
  Eigen::Vector2d centre_px{0, 0};           // by config.centre_method
  Eigen::Vector2d bbox_centre_px{0, 0};      // paper mode: centre of the bounding box
  Eigen::Vector2d subpixel_centre_px{0, 0};  // sub-pixel circle fit, sphere-offset corrected
  Eigen::Vector2d fitted_centre_px{0, 0};    // sub-pixel circle fit before the correction
  double radius_px = 0;                      // fitted circle radius (RHT radius as fallback)
  int pixel_count = 0;
  int x_min = 0, y_min = 0, x_max = 0, y_max = 0;  // inclusive bounding box
  double circle_support = 0;                       // RHT support in [0, 1]
  bool subpixel_ok = false;  // false: too few edge points, subpixel centre = bbox centre
};

struct DetectionResult {
  static constexpr int kMaxCandidates = 128;
  int num_markers = 0;                // 0..4, the largest circular regions, largest first
  std::array<MarkerBlob, 4> markers;  // = candidates[0 .. num_markers - 1]
  // Every circular region (the pattern's balls, loose balls, other round orange things), up
  // to kMaxCandidates, largest first, each with its centres computed. When more than four
  // are in view, the pattern need not be the four largest: the estimator searches subsets.
  // Entries from num_candidates on are stale (not cleared per frame).
  int num_candidates = 0;
  std::array<MarkerBlob, kMaxCandidates> candidates;
  int circular_regions = 0;  // all regions that passed the circle test (may exceed the list)
  int regions = 0, rejected_size = 0, rejected_aspect = 0, rejected_circle = 0;
  const char* reason = "";  // static text when num_markers < 4
};

// Per-region record of the last detect() call, for tests and GUIs.
enum class RegionVerdict : std::uint8_t {
  kCircle,
  kRejectedSize,
  kRejectedAspect,
  kRejectedCircle
};
struct RegionInfo {
  int pixel_count = 0;
  int contour_pixels = 0;
  int x_min = 0, y_min = 0, x_max = 0, y_max = 0;
  double circle_support = 0;
  RegionVerdict verdict = RegionVerdict::kRejectedSize;
};

class MarkerDetector {
 public:
  // The config must be valid (check validate() first); an invalid one is clamped to safe
  // values so detect() still never misbehaves. The camera model is copied; images passed
  // to detect() must have its size.
  MarkerDetector(const DetectorConfig& config, const CameraModel& camera);

  // Never throws. Bad input -> num_markers 0 and a reason. The first call at a given image
  // size allocates the label and stack buffers; later calls at that size do not allocate.
  void detect(const ImageView& image, DetectionResult* out);

  // Rebuilds the 32x32x32 colour table (not meant per frame).
  void setColourThresholds(const ColourThresholds& t);
  const DetectorConfig& config() const { return config_; }

  // The lookup table: true when the (quantised) colour counts as marker colour.
  bool isMarkerColour(std::uint8_t b, std::uint8_t g, std::uint8_t r) const {
    return colour_.accepts(b, g, r);
  }

  // Every colour region flood-filled in the last detect() call, in scan order.
  std::span<const RegionInfo> lastRegions() const { return {regions_.data(), num_regions_}; }

 private:
  struct Candidate {
    int region = 0;
    int label = 0;
    double cx = 0, cy = 0, r = 0;
  };
  // Where the grid lies and how its points are tested (the steps of detect()).
  struct Grid {
    int step = 4, ox = 0, oy = 0;
    bool bayer = false;
    bool pretest = false;  // R first: BGR, or every point on a red Bayer site
    bool vector = false;   // whole rows pre-tested by pretestRowSimd first
  };
  void prepare(int width, int height);
  void reset(DetectionResult* out) const;
  Grid placeGrid(const detector_detail::ColourSampler& sampler) const;
  // Scans the grid, filling a region from every new marker-colour point; returns the
  // number of circular regions, *region_limit when the scan stopped at max_regions.
  int scanGrid(const detector_detail::ColourSampler& sampler, const Grid& grid,
               DetectionResult* out, bool* region_limit);
  // Fills the region at (x, y) and gives its verdict; false when max_regions are filled.
  bool examineRegion(const detector_detail::ColourSampler& sampler, int x, int y,
                     DetectionResult* out, int* num_candidates);
  void reportCandidates(const detector_detail::ColourSampler& sampler, int num_candidates,
                        bool region_limit, DetectionResult* out);
  void subpixelCentre(const detector_detail::ColourSampler& sampler, const Candidate& c,
                      const RegionInfo& info, MarkerBlob* blob);

  DetectorConfig config_;
  CameraModel camera_;
  detector_detail::ColourTable colour_;

  // Per-frame state; sized at the first detect() for an image size.
  int width_ = 0, height_ = 0;
  std::vector<std::uint32_t> labels_;
  std::uint32_t frame_base_ = 0;
  std::vector<std::int32_t> stack_;
  std::vector<std::int32_t> contour_;
  std::vector<std::uint8_t> row_flags_;  // the vector pre-test's flags of one row
  std::vector<std::int32_t> contour_begin_;
  std::vector<RegionInfo> regions_;
  std::size_t num_regions_ = 0;
  std::vector<Candidate> candidates_;
  std::vector<double> rht_acc_;  // cx, cy, r, votes per accumulator cell
  std::vector<double> edge_x_, edge_y_;
};

}  // namespace pingpose
