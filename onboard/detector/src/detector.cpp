// MarkerDetector: the stages in order. Each stage has its own file: colour_table.cpp,
// scan.hpp / scan.cpp / scan_simd.cpp, regions.hpp / regions.cpp, subpixel_edges.hpp /
// subpixel_edges.cpp and circle_fit.hpp / circle_fit.cpp (see README.md).
#include "pingpose/detector/detector.hpp"
#include "pingpose/detector/detector_fields.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "circle_fit.hpp"
#include "colour_sampler.hpp"
#include "regions.hpp"
#include "scan.hpp"
#include "subpixel_edges.hpp"

namespace pingpose {

using detector_detail::ColourSampler;
using detector_detail::RowTriple;

std::optional<std::string> ColourThresholds::validate() const {
  if (auto e = checkRanges(*this)) return e;
  if (!(hue_max_deg > hue_min_deg) || hue_max_deg - hue_min_deg > 360.0)
    return std::string("hue_max_deg: must exceed hue_min_deg by at most 360");
  return std::nullopt;
}

std::optional<std::string> DetectorConfig::validate() const {
  if (auto e = checkRanges(*this)) return e;
  if (auto e = colour.validate()) return "colour." + *e;
  if (max_regions > 0 && max_regions < 4)
    return std::string("max_regions: must be 0 (no limit) or at least 4");
  if (max_region_pixels < min_region_pixels)
    return std::string("max_region_pixels: must be >= min_region_pixels");
  return std::nullopt;
}

MarkerDetector::MarkerDetector(const DetectorConfig& config, const CameraModel& camera)
    : config_(config), camera_(camera) {
  // Clamp an invalid config to something that cannot break the loops below.
  config_.grid_step_px = std::clamp(config_.grid_step_px, 1, 64);
  config_.rht_iterations = std::clamp(config_.rht_iterations, 1, 10000);
  config_.max_regions = static_cast<int>(
      std::clamp<long long>(config_.max_regions, kMaxRegionsRange.lo, kMaxRegionsRange.hi));
  if (config_.max_regions > 0) config_.max_regions = std::max(config_.max_regions, 4);
  if (!(config_.rht_tolerance_px > 0.0)) config_.rht_tolerance_px = 1.0;
  config_.min_bbox_px = std::max(1, config_.min_bbox_px);
  rht_acc_.resize(4 * static_cast<std::size_t>(config_.rht_iterations));
  setColourThresholds(config_.colour);
}

void MarkerDetector::setColourThresholds(const ColourThresholds& t) {
  config_.colour = t;
  colour_.build(t);
}

void MarkerDetector::prepare(int width, int height) {
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (width != width_ || height != height_ || labels_.size() != n) {
    width_ = width;
    height_ = height;
    labels_.assign(n, 0);
    stack_.resize(2 * n);  // runs: at most one per pixel
    contour_.resize(n);
    // One flag per red site of a row, and a word of zeros after the last (read 8 at a time).
    row_flags_.resize(static_cast<std::size_t>(width) / 4 + 16);
    // Edge points: at most two per row and two per column of one region.
    edge_x_.resize(4 * static_cast<std::size_t>(width + height));
    edge_y_.resize(edge_x_.size());
    // Each region is filled from a grid point not in an earlier one: the grid's point count
    // bounds their number, so without a configured limit none stops the scan.
    const int step = config_.grid_step_px;
    const std::size_t grid_points = static_cast<std::size_t>((width + step - 1) / step) *
                                    static_cast<std::size_t>((height + step - 1) / step);
    const std::size_t limit =
        config_.max_regions > 0 ? static_cast<std::size_t>(config_.max_regions) : grid_points;
    regions_.resize(limit);
    candidates_.resize(limit);
    contour_begin_.resize(limit + 1);
    frame_base_ = 0;
  }
  // Labels >= frame_base_ belong to this frame: frame_base_ itself marks "tested, not
  // marker colour", frame_base_ + 1 + k marks region k. Older labels read as unvisited,
  // so the image never needs clearing, except when the counter wraps.
  const std::uint32_t per_frame = static_cast<std::uint32_t>(regions_.size()) + 2;
  if (frame_base_ == 0 || frame_base_ > std::numeric_limits<std::uint32_t>::max() - 2 * per_frame) {
    std::fill(labels_.begin(), labels_.end(), 0u);
    frame_base_ = 1;
  } else {
    frame_base_ += per_frame;
  }
}

namespace {

// The reason an image cannot be scanned, or nullptr.
const char* inputError(const ImageView& image, const CameraModel& camera) {
  if (image.data == nullptr) return "image has no data";
  if (image.width < 4 || image.height < 4) return "image smaller than 4 x 4 pixels";
  if (image.width > 0xFFFF || image.height > 0xFFFF) return "image larger than 65535 pixels";
  if (image.stride_bytes < image.width * image.channels()) return "image stride shorter than a row";
  if (image.width != camera.width_px || image.height != camera.height_px)
    return "image size differs from the camera model";
  const int fmt = static_cast<int>(image.format);
  if (fmt < 0 || fmt > static_cast<int>(PixelFormat::kBgr)) return "unknown pixel format";
  return nullptr;
}

}  // namespace

MarkerDetector::Grid MarkerDetector::placeGrid(const ColourSampler& sampler) const {
  Grid g;
  g.step = config_.grid_step_px;
  g.bayer = isBayer(sampler.image.format);
  g.pretest = !g.bayer;
  // With an even step every grid point has the same Bayer site: put it on red, whose raw
  // value is then the pixel's R estimate, for a one-load pre-test.
  if (g.bayer && g.step % 2 == 0) {
    for (int c = 0; c < 4; ++c)
      if (sampler.bayer_channel[c] == 2) g.ox = c & 1, g.oy = c >> 1;
    g.pretest = true;
  }
  g.vector = g.bayer && g.pretest && g.step == 4 && config_.vector_scan &&
             detector_detail::pretestSimdAvailable();
  return g;
}

bool MarkerDetector::examineRegion(const ColourSampler& sampler, int x, int y, DetectionResult* out,
                                   int* num_candidates) {
  if (num_regions_ == regions_.size()) return false;
  const std::uint32_t label = frame_base_ + 1 + static_cast<std::uint32_t>(num_regions_);
  RegionInfo& info = regions_[num_regions_];
  info = RegionInfo{};
  const detector_detail::FillBuffers buffers{labels_.data(), width_, height_, stack_.data(),
                                             contour_.data()};
  const int begin = contour_begin_[num_regions_];
  const int end =
      detector_detail::floodFill(buffers, sampler, colour_, frame_base_, x, y, label, begin, &info);
  contour_begin_[num_regions_ + 1] = end;
  const int bw = info.x_max - info.x_min + 1, bh = info.y_max - info.y_min + 1;
  const double aspect = static_cast<double>(std::max(bw, bh)) / std::min(bw, bh);
  detector_detail::Circle circle;
  double support = 0;
  const std::uint64_t seed =
      config_.seed ^ (0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(num_regions_) + 1));
  if (info.pixel_count < config_.min_region_pixels ||
      info.pixel_count > config_.max_region_pixels || bw < config_.min_bbox_px ||
      bh < config_.min_bbox_px) {
    info.verdict = RegionVerdict::kRejectedSize;
    ++out->rejected_size;
  } else if (aspect > config_.max_aspect_ratio) {
    info.verdict = RegionVerdict::kRejectedAspect;
    ++out->rejected_aspect;
  } else if (!detector_detail::circleTest(
                 {contour_.data() + begin, static_cast<std::size_t>(end - begin)}, info, config_,
                 seed, rht_acc_.data(), &circle, &support)) {
    info.circle_support = support;
    info.verdict = RegionVerdict::kRejectedCircle;
    ++out->rejected_circle;
  } else {
    info.circle_support = support;
    info.verdict = RegionVerdict::kCircle;
    Candidate& c = candidates_[static_cast<std::size_t>((*num_candidates)++)];
    c.region = static_cast<int>(num_regions_);
    c.label = static_cast<int>(label);
    c.cx = circle.cx, c.cy = circle.cy, c.r = circle.r;
  }
  ++num_regions_;
  return true;
}

int MarkerDetector::scanGrid(const ColourSampler& sampler, const Grid& grid, DetectionResult* out,
                             bool* region_limit) {
  const ImageView& image = sampler.image;
  const int w = width_, h = height_, step = grid.step;
  int num_candidates = 0;
  bool limit = false;
  std::uint8_t* flags = row_flags_.data();
  for (int y = grid.oy; y < h && !limit; y += step) {
    const RowTriple rows{image.row(y), image.row(y > 0 ? y - 1 : y + 1),
                         image.row(y < h - 1 ? y + 1 : y - 1)};
    const std::uint32_t* lrow = labels_.data() + static_cast<std::size_t>(y) * w;
    // One grid point: the exact colour test, cheapest test first, then the label (a cache
    // miss more often than not) only for marker colour, then the fill of a new region.
    // false: the region limit is reached.
    const auto visit = [&](int x) -> bool {
      if (grid.pretest && grid.bayer && x > 0 && x < w - 1) {
        if (!detector_detail::redSiteIsMarker(colour_, rows, x)) return true;
      } else if (!grid.bayer) {
        if (!detector_detail::bgrIsMarker(colour_, rows.row + 3 * x)) return true;
      } else if ((grid.pretest && rows.row[x] < colour_.rMin()) ||
                 !sampler.isMarkerPixel(colour_, x, y)) {
        return true;
      }
      if (lrow[x] >= frame_base_) return true;  // inside a region filled already
      return examineRegion(sampler, x, y, out, &num_candidates);
    };
    int x = grid.ox;
    if (grid.vector) {
      // The row's pre-test first, then the exact test of its survivors, in scan order. The
      // pre-tested sites lie in 1 .. w - 3 (pretestRowSimd reads one pixel beyond a site's
      // right neighbour).
      const int x_first = grid.ox >= 1 ? grid.ox : grid.ox + step;
      const int n = x_first <= w - 3 ? (w - 3 - x_first) / 4 + 1 : 0;
      detector_detail::pretestRowSimd(rows, x_first, n, colour_.bounds(), flags);
      std::fill(flags + n, flags + n + 8, std::uint8_t{0});
      for (; x < x_first && !limit; x += step) limit = !visit(x);
      for (int i = 0; i < n && !limit; i += 8) {
        std::uint64_t word;  // eight flags: most words are zero
        std::copy(flags + i, flags + i + 8, reinterpret_cast<std::uint8_t*>(&word));
        if (word == 0) continue;
        for (int j = i; j < i + 8 && !limit; ++j)
          if (flags[j]) limit = !visit(x_first + 4 * j);
      }
      x = x_first + 4 * n;
    }
    for (; x < w && !limit; x += step) limit = !visit(x);
  }
  *region_limit = limit;
  return num_candidates;
}

void MarkerDetector::subpixelCentre(const ColourSampler& sampler, const Candidate& cand,
                                    const RegionInfo& info, MarkerBlob* blob) {
  const detector_detail::EdgeRegion region{
      labels_.data(), static_cast<std::uint32_t>(cand.label), &info, cand.cx, cand.cy, cand.r};
  double* ex = edge_x_.data();
  double* ey = edge_y_.data();
  int n_full = 0;
  const int n = detector_detail::collectEdgePoints(sampler, region, ex, ey,
                                                   static_cast<int>(edge_x_.size()), &n_full);
  double cx, cy, r;
  if (detector_detail::fitCircle(ex, ey, n, n_full, detector_detail::kNoRedLineWeight, &cx, &cy,
                                 &r) &&
      std::abs(cx - cand.cx) < cand.r + 2 && std::abs(cy - cand.cy) < cand.r + 2) {
    blob->fitted_centre_px = Eigen::Vector2d(cx, cy);
    blob->radius_px = r;
    blob->subpixel_centre_px = detector_detail::sphereCorrected(
        camera_, blob->fitted_centre_px,
        detector_detail::radialSemiAxis(camera_, ex, ey, n, cx, cy, r));
    blob->subpixel_ok = true;
  } else {
    blob->fitted_centre_px = blob->bbox_centre_px;
    blob->subpixel_centre_px = blob->bbox_centre_px;
    blob->radius_px = cand.r;
    blob->subpixel_ok = false;
  }
}

void MarkerDetector::reportCandidates(const ColourSampler& sampler, int num_candidates,
                                      bool region_limit, DetectionResult* out) {
  // The largest circular regions, largest first; ties keep scan order.
  const int keep = std::min(num_candidates, DetectionResult::kMaxCandidates);
  std::partial_sort(candidates_.begin(), candidates_.begin() + keep,
                    candidates_.begin() + num_candidates,
                    [this](const Candidate& a, const Candidate& b) {
                      const int pa = regions_[static_cast<std::size_t>(a.region)].pixel_count;
                      const int pb = regions_[static_cast<std::size_t>(b.region)].pixel_count;
                      return pa != pb ? pa > pb : a.region < b.region;
                    });
  for (int i = 0; i < keep; ++i) {
    const Candidate& c = candidates_[static_cast<std::size_t>(i)];
    const RegionInfo& info = regions_[static_cast<std::size_t>(c.region)];
    MarkerBlob& m = out->candidates[static_cast<std::size_t>(i)];
    m.pixel_count = info.pixel_count;
    m.x_min = info.x_min, m.x_max = info.x_max, m.y_min = info.y_min, m.y_max = info.y_max;
    m.circle_support = info.circle_support;
    m.bbox_centre_px =
        Eigen::Vector2d(0.5 * (info.x_min + info.x_max), 0.5 * (info.y_min + info.y_max));
    subpixelCentre(sampler, c, info, &m);
    m.centre_px = config_.centre_method == CentreMethod::kBoundingBox ? m.bbox_centre_px
                                                                      : m.subpixel_centre_px;
    if (i < 4) out->markers[static_cast<std::size_t>(i)] = m;
  }
  out->num_candidates = keep;
  out->circular_regions = num_candidates;
  out->num_markers = std::min(keep, 4);
  if (keep < 4) {
    out->reason = region_limit ? "region limit reached before four circular regions were found"
                               : "fewer than four circular orange regions";
  }
}

void MarkerDetector::reset(DetectionResult* out) const {
  // The blob arrays are left as they are: only entries below the counts are read.
  out->num_markers = out->num_candidates = out->circular_regions = 0;
  out->regions = out->rejected_size = out->rejected_aspect = out->rejected_circle = 0;
  out->reason = "";
}

void MarkerDetector::detect(const ImageView& image, DetectionResult* out) {
  if (out == nullptr) return;
  reset(out);
  num_regions_ = 0;
  if (const char* error = inputError(image, camera_)) {
    out->reason = error;
    return;
  }
  prepare(image.width, image.height);
  ColourSampler sampler;
  sampler.reset(image);
  const Grid grid = placeGrid(sampler);
  if (colour_.rMin() > 255) {
    out->reason = "colour thresholds accept no colour";
    return;
  }
  contour_begin_[0] = 0;
  bool region_limit = false;
  const int num_candidates = scanGrid(sampler, grid, out, &region_limit);
  out->regions = static_cast<int>(num_regions_);
  reportCandidates(sampler, num_candidates, region_limit, out);
}

}  // namespace pingpose
