#pragma once
// Stage 3, regions: the scan-line flood fill that labels a colour region and records its
// boundary pixels, and the circle test (Randomized Hough Transform, least-squares
// refinement, support, disc test) on those boundary pixels.
#include <algorithm>
#include <cstdint>
#include <span>

#include "colour_sampler.hpp"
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
// region's size, not its bounding box's. Every pixel is colour-tested (the sampler's colour
// against the table) at most once. Writes the boundary pixels (run ends, image borders,
// pixels with an upper or lower neighbour outside) to contour[contour_begin ..] and returns
// the end; fills the info's pixel count, bounding box and contour_pixels.
int floodFill(const FillBuffers& buf, const ColourSampler& sampler, const ColourTable& table,
              std::uint32_t not_marker, int seed_x, int seed_y, std::uint32_t label,
              int contour_begin, RegionInfo* info);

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
