#pragma once
// Stage 3, regions: the scan-line flood fill that labels a colour region and records its
// boundary pixels, and the circle test (Randomized Hough Transform, least-squares
// refinement, support, disc test) on those boundary pixels.
#include <algorithm>
#include <cstdint>
#include <span>

#include "pingpose/detector/detector.hpp"

namespace pingpose::detector_detail {

// Pixel positions packed in 32 bits (images are at most 65535 px wide and high).
inline std::uint32_t packXy(int x, int y) {
  return (static_cast<std::uint32_t>(y) << 16) | static_cast<std::uint32_t>(x);
}
inline int unpackX(std::uint32_t p) {
  return static_cast<int>(p & 0xFFFFu);
}
inline int unpackY(std::uint32_t p) {
  return static_cast<int>(p >> 16);
}

// The label image and the fill's work space. Labels >= not_marker belong to this frame:
// not_marker itself marks "tested, not marker colour", larger values regions; smaller
// values read as unvisited.
struct FillBuffers {
  std::uint32_t* labels = nullptr;  // width * height
  int width = 0, height = 0;
  std::int32_t* runs = nullptr;     // 2 * width * height: at most one run per pixel
  std::int32_t* contour = nullptr;  // width * height packed boundary pixels
};

// Scan-line fill from the seed (a marker pixel not yet labelled): a region is a set of
// maximal runs of marker pixels, 4-connected from row to row. The runs array is the work
// list and the record at once, so the pass for the boundary pixels afterwards costs the
// region's size, not its bounding box's. Every pixel is colour-tested (is_marker(x, y)) at
// most once. Writes the boundary pixels (run ends, image borders, pixels with an upper or
// lower neighbour outside) to contour[contour_begin ..] and returns the end; fills the
// info's pixel count, bounding box and contour_pixels.
template <class IsMarker>
int floodFill(const FillBuffers& buf, std::uint32_t not_marker, int seed_x, int seed_y,
              std::uint32_t label, int contour_begin, const IsMarker& is_marker, RegionInfo* info) {
  const int w = buf.width, h = buf.height;
  std::int32_t* runs = buf.runs;  // pairs: packXy(x_left, y), x_right
  std::uint32_t* labels = buf.labels;
  const auto claim = [&](int x, std::uint32_t* lrow, int y) {
    std::uint32_t& l = lrow[x];
    // Any other label of this frame is "not marker colour" or this region: a 4-connected
    // region is complete when its fill ends, so no other region can touch it.
    if (l >= not_marker) return false;
    if (is_marker(x, y)) {
      l = label;
      return true;
    }
    l = not_marker;
    return false;
  };
  int count = 0, x_min = seed_x, x_max = seed_x, y_min = seed_y, y_max = seed_y;
  int num_runs = 0;
  // Extends the run through (x, y), which is claimed already, and records it.
  const auto addRun = [&](int x, int y) {
    std::uint32_t* lrow = labels + static_cast<std::size_t>(y) * w;
    int a = x, b = x;
    while (a > 0 && claim(a - 1, lrow, y)) --a;
    while (b < w - 1 && claim(b + 1, lrow, y)) ++b;
    runs[2 * num_runs] = static_cast<std::int32_t>(packXy(a, y));
    runs[2 * num_runs + 1] = b;
    ++num_runs;
    count += b - a + 1;
    x_min = std::min(x_min, a), x_max = std::max(x_max, b);
    y_min = std::min(y_min, y), y_max = std::max(y_max, y);
    return b;
  };
  labels[static_cast<std::size_t>(seed_y) * w + seed_x] = label;
  addRun(seed_x, seed_y);
  for (int k = 0; k < num_runs; ++k) {
    const std::uint32_t p = static_cast<std::uint32_t>(runs[2 * k]);
    const int xl = unpackX(p), y = unpackY(p), xr = runs[2 * k + 1];
    for (int ny = y - 1; ny <= y + 1; ny += 2) {
      if (ny < 0 || ny >= h) continue;
      std::uint32_t* lrow = labels + static_cast<std::size_t>(ny) * w;
      for (int x = xl; x <= xr; ++x)
        if (claim(x, lrow, ny)) x = addRun(x, ny) + 1;
    }
  }
  int contour_end = contour_begin;
  std::int32_t* contour = buf.contour;
  for (int k = 0; k < num_runs; ++k) {
    const std::uint32_t p = static_cast<std::uint32_t>(runs[2 * k]);
    const int xl = unpackX(p), y = unpackY(p), xr = runs[2 * k + 1];
    const std::uint32_t* up = y > 0 ? labels + static_cast<std::size_t>(y - 1) * w : nullptr;
    const std::uint32_t* dn = y < h - 1 ? labels + static_cast<std::size_t>(y + 1) * w : nullptr;
    for (int x = xl; x <= xr; ++x) {
      const bool boundary =
          x == xl || x == xr || up == nullptr || dn == nullptr || up[x] != label || dn[x] != label;
      if (boundary) contour[contour_end++] = static_cast<std::int32_t>(packXy(x, y));
    }
  }
  info->pixel_count = count;
  info->x_min = x_min, info->x_max = x_max, info->y_min = y_min, info->y_max = y_max;
  info->contour_pixels = contour_end - contour_begin;
  return contour_end;
}

struct Circle {
  double cx = 0, cy = 0, r = 0;
};

// Circle test of a region from its boundary pixels (packXy). rht_acc holds 4 doubles per
// config.rht_iterations; seed seeds this region's draws. Sets *circle (the refined best
// circle, when there is one) and *support (fraction of boundary pixels within the
// tolerance band of it, 0 without one); true when the region passes the support and disc
// tests of config.
bool circleTest(std::span<const std::int32_t> contour, const RegionInfo& info,
                const DetectorConfig& config, std::uint64_t seed, double* rht_acc, Circle* circle,
                double* support);

}  // namespace pingpose::detector_detail
