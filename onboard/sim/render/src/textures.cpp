#include "textures.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <mutex>
#include <random>

namespace pingpose::sim {
namespace {

constexpr int kT = kTextureTileTexels;
constexpr double kTwoPi = 6.283185307179586;

std::uint16_t level(double albedo) {
  return static_cast<std::uint16_t>(std::clamp(albedo, 0.0, 1.0) * (kAlbedoLevels - 1) + 0.5);
}

// Drawn straight into albedo levels: the tiles are large, and touching less memory keeps
// construction fast.
struct Canvas {
  std::array<std::vector<std::uint16_t>, 3>* ch;
  explicit Canvas(std::array<std::vector<std::uint16_t>, 3>* out) : ch(out) {
    for (auto& c : *ch) c.resize(static_cast<std::size_t>(kT) * kT);
  }
  void set(int a, int b, const Eigen::Vector3d& bgr) {
    const std::size_t i = static_cast<std::size_t>(b & (kT - 1)) * kT + (a & (kT - 1));
    for (int c = 0; c < 3; ++c) (*ch)[c][i] = level(bgr[c]);
  }
};

// Linear BGR from hue (deg), saturation and value.
Eigen::Vector3d hsvToBgr(double h, double s, double v) {
  h = std::fmod(h, 360.0) / 60.0;
  const int sector = static_cast<int>(h);
  const double f = h - sector;
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r, g, b;
  switch (sector) {
    case 0:
      r = v, g = t, b = p;
      break;
    case 1:
      r = q, g = v, b = p;
      break;
    case 2:
      r = p, g = v, b = t;
      break;
    case 3:
      r = p, g = q, b = v;
      break;
    case 4:
      r = t, g = p, b = v;
      break;
    default:
      r = v, g = p, b = q;
      break;
  }
  return {b, g, r};
}

Eigen::Vector3d randomColour(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng) < 0.35) {
    const double g = 0.02 + 0.8 * u(rng) * u(rng) + 0.03 * u(rng);
    return {g, g, g};
  }
  const double hue = 360.0 * u(rng);
  double sat = 0.15 + 0.8 * u(rng);
  const double val = 0.05 + 0.75 * u(rng);
  // Keep the marker's colour family (red through yellow) unsaturated in the clutter.
  const bool orange_family = hue >= 345.0 || hue <= 60.0;
  if (orange_family) sat = std::min(sat, 0.3);
  return hsvToBgr(hue, sat, val);
}

void drawRect(Canvas* cv, std::mt19937& rng, int a0, int b0, int wa, int wb) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d c1 = randomColour(rng);
  const bool gradient = u(rng) < 0.3;
  const Eigen::Vector3d c2 = gradient ? randomColour(rng) : c1;
  const bool along_a = u(rng) < 0.5;
  for (int b = 0; b < wb; ++b)
    for (int a = 0; a < wa; ++a) {
      const double s = along_a ? (wa > 1 ? a / (wa - 1.0) : 0.0) : (wb > 1 ? b / (wb - 1.0) : 0.0);
      cv->set(a0 + a, b0 + b, (1.0 - s) * c1 + s * c2);
    }
}

void baseGradient(Canvas* cv, std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Vector3d base = randomColour(rng);
  const double g = lo + (hi - lo) * u(rng);
  base = 0.5 * base + Eigen::Vector3d::Constant(0.5 * g);
  const double pa = kTwoPi * u(rng), pb = kTwoPi * u(rng);
  std::vector<double> ka(kT), kb(kT);
  for (int i = 0; i < kT; ++i) {
    ka[i] = 0.25 * std::cos(kTwoPi * i / kT + pa);
    kb[i] = std::cos(kTwoPi * i / kT + pb);
  }
  for (int b = 0; b < kT; ++b)
    for (int a = 0; a < kT; ++a) {
      // Periodic in both directions, so the tile is seamless.
      const std::size_t i = static_cast<std::size_t>(b) * kT + a;
      const double k = 1.0 + ka[a] * kb[b];
      for (int c = 0; c < 3; ++c) (*cv->ch)[c][i] = level(base[c] * k);
    }
}

int randomSize(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
  return static_cast<int>(std::exp(u(rng)));
}

}  // namespace

TextureSet makeRoomTextures(std::uint32_t seed, const std::vector<ClutterRect>& patches,
                            double tile_size_m) {
  std::mt19937 rng(seed * 2654435761u + 12345u);
  std::uniform_int_distribution<int> pos(0, kT - 1);
  const double texels_per_m = kT / tile_size_m;
  TextureSet set;
  {
    Canvas wall(&set.wall);
    baseGradient(&wall, rng, 0.15, 0.5);
    // One draw per statement, last argument first: the order of function arguments is
    // unspecified (GCC: last to first on x86-64, first to last on aarch64), and the
    // textures must not depend on the architecture. The x86-64 build's order.
    for (int i = 0; i < 260; ++i) {
      const int wb = randomSize(rng, 6, 260), wa = randomSize(rng, 6, 260);
      const int b0 = pos(rng), a0 = pos(rng);
      drawRect(&wall, rng, a0, b0, wa, wb);
    }
    for (const ClutterRect& p : patches) {
      const int a0 =
          static_cast<int>(std::floor((p.centre_m.x() - 0.5 * p.size_m.x()) * texels_per_m));
      const int b0 =
          static_cast<int>(std::floor((p.centre_m.y() - 0.5 * p.size_m.y()) * texels_per_m));
      const int wa = std::max(1, static_cast<int>(std::lround(p.size_m.x() * texels_per_m)));
      const int wb = std::max(1, static_cast<int>(std::lround(p.size_m.y() * texels_per_m)));
      for (int b = 0; b < std::min(wb, kT); ++b)
        for (int a = 0; a < std::min(wa, kT); ++a) wall.set(a0 + a, b0 + b, p.bgr);
    }
  }
  {
    Canvas floor(&set.floor);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    // Floor tiles of 0.3 m with dark joints, then rugs and boxes.
    const int tile = std::max(4, static_cast<int>(std::lround(0.3 * texels_per_m)));
    const Eigen::Vector3d tint = 0.5 * randomColour(rng) + Eigen::Vector3d::Constant(0.1);
    for (int tb = 0; tb * tile < kT; ++tb)
      for (int ta = 0; ta * tile < kT; ++ta) {
        const Eigen::Vector3d c = tint * (0.6 + 0.8 * u(rng));
        for (int b = 0; b < tile; ++b)
          for (int a = 0; a < tile; ++a) {
            const bool joint = a < 2 || b < 2;
            floor.set(ta * tile + a, tb * tile + b, joint ? Eigen::Vector3d(0.04, 0.04, 0.04) : c);
          }
      }
    for (int i = 0; i < 40; ++i) {  // draws in the wall's order (above)
      const int wb = randomSize(rng, 20, 300), wa = randomSize(rng, 20, 300);
      const int b0 = pos(rng), a0 = pos(rng);
      drawRect(&floor, rng, a0, b0, wa, wb);
    }
  }
  return set;
}

std::shared_ptr<const TextureSet> sharedRoomTextures(std::uint32_t seed,
                                                     const std::vector<ClutterRect>& patches,
                                                     double tile_size_m) {
  struct Entry {
    std::uint32_t seed;
    std::vector<ClutterRect> patches;
    double tile_size_m;
    std::shared_ptr<const TextureSet> set;
  };
  static std::mutex mutex;
  static std::deque<Entry> cache;
  auto same = [&](const Entry& e) {
    if (e.seed != seed || e.tile_size_m != tile_size_m || e.patches.size() != patches.size())
      return false;
    for (std::size_t i = 0; i < patches.size(); ++i)
      if (e.patches[i].centre_m != patches[i].centre_m ||
          e.patches[i].size_m != patches[i].size_m || e.patches[i].bgr != patches[i].bgr)
        return false;
    return true;
  };
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const Entry& e : cache)
      if (same(e)) return e.set;
  }
  auto set = std::make_shared<const TextureSet>(makeRoomTextures(seed, patches, tile_size_m));
  std::lock_guard<std::mutex> lock(mutex);
  cache.push_back({seed, patches, tile_size_m, set});
  constexpr std::size_t kKeep = 3;
  if (cache.size() > kKeep) cache.pop_front();
  return set;
}

}  // namespace pingpose::sim
