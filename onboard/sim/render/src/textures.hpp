#pragma once
// Procedural, seeded albedo textures of the room (back wall and floor), internal to the
// renderer. Tiles repeat; texel (a, b) is stored at b * kTextureTileTexels + a.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace pingpose::sim {

inline constexpr int kTextureTileTexels = 1024;  // per side, power of two
inline constexpr int kAlbedoLevels = 1024;       // albedo quantised to 1 / (levels - 1)

struct ClutterRect {
  Eigen::Vector2d centre_m;  // (a, b) tile coordinates in metres
  Eigen::Vector2d size_m;
  Eigen::Vector3d bgr;  // linear reflectance
};

struct TextureSet {
  // Per channel B, G, R: albedo levels 0..kAlbedoLevels-1. Wall a = x_P, b = y_P; floor
  // a = y_P, b = z_P.
  std::array<std::vector<std::uint16_t>, 3> wall, floor;
};

// Random rectangles of many colours and grey levels, some with gradients, over a seamless
// gradient; no saturated reds/oranges/yellows (those come only from `patches`, drawn on the
// wall last). tile_size_m is the side of a tile in metres.
TextureSet makeRoomTextures(std::uint32_t seed, const std::vector<ClutterRect>& patches,
                            double tile_size_m);

// Same, shared: the last few generated sets are kept process-wide (thread-safe), so many
// renderers of the same room (tests, benchmarks) do not regenerate them.
std::shared_ptr<const TextureSet> sharedRoomTextures(std::uint32_t seed,
                                                     const std::vector<ClutterRect>& patches,
                                                     double tile_size_m);

}  // namespace pingpose::sim
