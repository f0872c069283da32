#include "pingpose/sim/renderer.hpp"
#include "pingpose/sim/render_fields.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <utility>

#include "srgb.hpp"
#include "textures.hpp"

namespace pingpose::sim {
namespace {

constexpr int kTile = kTextureTileTexels;  // texels per tile side (power of two)
constexpr int kTileMask = kTile - 1;
constexpr std::int32_t kTile2 = kTile * kTile;
constexpr std::int32_t kBoardCode = 2 * kTile2;
constexpr std::int32_t kVoidCode = 2 * kTile2 + 1;
constexpr int kNormalTableSize = 1 << 17;
constexpr int kEncodeLutSize = 4096;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

bool finiteIn(const Eigen::Vector3d& v, double lo, double hi) {
  return v.allFinite() && v.minCoeff() >= lo && v.maxCoeff() <= hi;
}

// Per-frame constants of the plane pass, as floats for the vectorised loop.
struct PlaneParams {
  float m[9];        // R_pattern_camera, row-major
  float ox, oy, oz;  // camera centre in P
  float kb, kw, kf;  // plane offsets from the camera: z_board - oz, z_wall - oz, x_floor - ox
  float zw, xf;      // wall z, floor x
  float bx0, bx1, by0, by1;  // board rectangle in P
  float texels_per_m;
};

inline std::int32_t texel(float a, float b, float s) {
  // Clamp (NaN goes to the low bound) so the int conversion is defined; the offset is a
  // multiple of the tile so the wrap is continuous through zero.
  float fa = a * s, fb = b * s;
  fa = fa > -4.0e6f ? fa : -4.0e6f;
  fa = fa < 4.0e6f ? fa : 4.0e6f;
  fb = fb > -4.0e6f ? fb : -4.0e6f;
  fb = fb < 4.0e6f ? fb : 4.0e6f;
  const std::int32_t ia = static_cast<std::int32_t>(fa + 4194304.0f) & kTileMask;
  const std::int32_t ib = static_cast<std::int32_t>(fb + 4194304.0f) & kTileMask;
  return ib * kTile + ia;
}

// What each pixel's ray hits first among board, wall and floor: a texture index (wall
// tile, then floor tile) or kBoardCode / kVoidCode. Planes are intersected through the
// pixel's ray (x, y, 1) rotated into P, i.e. a homography of the bearing. The hottest loop
// of the renderer: branch-free so it vectorises, and cloned for wider vector units.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define PINGPOSE_RENDER_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define PINGPOSE_RENDER_CLONES
#endif

PINGPOSE_RENDER_CLONES
void planeCodes(const float* __restrict rx, const float* __restrict ry, int n, const PlaneParams& p,
                bool background, std::int32_t* __restrict code) {
  const float m0 = p.m[0], m1 = p.m[1], m2 = p.m[2], m3 = p.m[3], m4 = p.m[4], m5 = p.m[5],
              m6 = p.m[6], m7 = p.m[7], m8 = p.m[8];
  const float ox = p.ox, oy = p.oy, oz = p.oz, kb = p.kb, kw = p.kw, kf = p.kf, zw = p.zw,
              xf = p.xf, bx0 = p.bx0, bx1 = p.bx1, by0 = p.by0, by1 = p.by1, s = p.texels_per_m;
  for (int i = 0; i < n; ++i) {
    const float bx = rx[i], by = ry[i];
    const float dx = m0 * bx + m1 * by + m2;
    const float dy = m3 * bx + m4 * by + m5;
    const float dz = m6 * bx + m7 * by + m8;
    const float iz = 1.0f / dz;
    const float ax = dx * iz, ay = dy * iz;
    const float pbx = ox + kb * ax, pby = oy + kb * ay;
    const bool board = (kb * iz > 0.0f) & (pbx >= bx0) & (pbx <= bx1) & (pby >= by0) & (pby <= by1);
    const float pwx = ox + kw * ax, pwy = oy + kw * ay;
    const bool wall = (kw * iz > 0.0f) & (pwx < xf);
    const float ix = 1.0f / dx;
    const float pfy = oy + kf * (dy * ix), pfz = oz + kf * (dz * ix);
    const bool flo = (kf * ix > 0.0f) & (pfz > zw);
    // Only one of wall and floor can be the first hit, so one texel lookup serves both.
    const std::int32_t c = texel(wall ? pwx : pfy, wall ? pwy : pfz, s) + (wall ? 0 : kTile2);
    const bool room_hit = (wall | flo) & background;
    const std::int32_t room = room_hit ? c : kVoidCode;
    code[i] = board ? kBoardCode : room;
  }
}

// Shot + read noise in output DN, then rounding to 8 bit.
PINGPOSE_RENDER_CLONES
void addNoise(const float* __restrict values, const float* __restrict noise, int n, float inv_gain,
              float read2, std::uint8_t* __restrict out) {
  for (int i = 0; i < n; ++i) {
    const float v0 = values[i];
    const float sigma = std::sqrt(v0 * inv_gain + read2);
    float v = v0 + sigma * noise[i];
    v = v > 0.0f ? v : 0.0f;
    v = v < 255.0f ? v : 255.0f;
    out[i] = static_cast<std::uint8_t>(static_cast<int>(v + 0.5f));
  }
}

}  // namespace

std::optional<std::string> RenderConfig::validate() const {
  if (auto e = checkRanges(*this)) return e;
  if (!finiteIn(void_bgr, 0.0, 1.0)) return "void_bgr: each channel must be in [0, 1]";
  if (!(light_dir_pattern.norm() > 1e-9)) return "light_dir_pattern: must be a non-zero vector";
  for (std::size_t i = 0; i < distractors.size(); ++i) {
    const Distractor& d = distractors[i];
    const std::string key = "distractors[" + std::to_string(i) + "]";
    if (!d.centre_pattern_m.allFinite()) return key + ".centre_pattern_m: must be finite";
    if (!(std::isfinite(d.diameter_m) && d.diameter_m > 0.0))
      return key + ".diameter_m: must be > 0";
    if (!finiteIn(d.bgr, 0.0, 1.0)) return key + ".bgr: each channel must be in [0, 1]";
  }
  const std::pair<const char*, const cv::Mat*> photos[] = {{"wall_photo", wall_photo.get()},
                                                           {"floor_photo", floor_photo.get()}};
  for (const auto& [key, photo] : photos)
    if (photo && (photo->empty() || photo->type() != CV_8UC3))
      return std::string(key) + ": must be a non-empty 8-bit BGR image";
  for (std::size_t i = 0; i < clutter_patches.size(); ++i) {
    const ClutterPatch& c = clutter_patches[i];
    const std::string key = "clutter_patches[" + std::to_string(i) + "]";
    if (!c.centre_wall_m.allFinite()) return key + ".centre_wall_m: must be finite";
    if (!(c.size_m.allFinite() && c.size_m.minCoeff() > 0.0))
      return key + ".size_m: must be > 0 in both directions";
    if (!finiteIn(c.bgr, 0.0, 1.0)) return key + ".bgr: each channel must be in [0, 1]";
  }
  return std::nullopt;
}

Renderer::Renderer(CameraModel camera, Pattern pattern, RenderConfig config)
    : camera_(std::move(camera)), pattern_(std::move(pattern)) {
  assert(!camera_.validate());
  assert(!pattern_.validate());
  const int w = camera_.width_px, h = camera_.height_px;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  ray_x_.resize(n);
  ray_y_.resize(n);
  row_y_min_.assign(h, 1e30f);
  row_y_max_.assign(h, -1e30f);
  col_x_min_.assign(w, 1e30f);
  col_x_max_.assign(w, -1e30f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector2d xy = camera_.hasDistortion()
                                     ? camera_.undistortPixel(Eigen::Vector2d(x, y))
                                     : Eigen::Vector2d((x - camera_.cx_px) / camera_.fx_px,
                                                       (y - camera_.cy_px) / camera_.fy_px);
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      ray_x_[i] = static_cast<float>(xy.x());
      ray_y_[i] = static_cast<float>(xy.y());
      row_y_min_[y] = std::min(row_y_min_[y], ray_y_[i]);
      row_y_max_[y] = std::max(row_y_max_[y], ray_y_[i]);
      col_x_min_[x] = std::min(col_x_min_[x], ray_x_[i]);
      col_x_max_[x] = std::max(col_x_max_[x], ray_x_[i]);
    }
  }
  std::mt19937_64 rng(0x5EEDF00Dull);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  normals_.resize(kNormalTableSize);
  for (float& v : normals_) v = normal(rng);

  for (int i = 0; i < 256; ++i) decode_lut_[i] = static_cast<float>(srgbDecode(i / 255.0));
  encode_lut_.resize(kEncodeLutSize + 1);
  for (int i = 0; i <= kEncodeLutSize; ++i) {
    const double s = static_cast<double>(i) / kEncodeLutSize;
    encode_lut_[i] = static_cast<float>(255.0 * srgbEncode(s * s));
  }
  row_code_.resize(w);
  row_values_.resize(static_cast<std::size_t>(w) * 3);
  row_accum_.resize(static_cast<std::size_t>(w) * 3);
  setConfig(config);
}

void Renderer::setConfig(const RenderConfig& config) {
  assert(!config.validate());
  const RenderConfig old = config_;
  config_ = config;
  config_.motion_blur_samples = std::max(1, config_.motion_blur_samples);
  light_dir_pattern_ = config_.light_dir_pattern.normalized();
  channels_ = isBayer(config_.format) ? 1 : 3;
  const std::size_t num_spheres = 4 + config_.distractors.size();
  active_.reserve(num_spheres);
  blur_poses_.resize(config_.motion_blur_samples);
  for (PoseState& p : blur_poses_) p.spheres.resize(num_spheres);

  auto patchesEqual = [](const std::vector<ClutterPatch>& a, const std::vector<ClutterPatch>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i].centre_wall_m != b[i].centre_wall_m || a[i].size_m != b[i].size_m ||
          a[i].bgr != b[i].bgr)
        return false;
    return true;
  };
  const bool same =
      baked_ && old.board_bgr == config_.board_bgr && old.void_bgr == config_.void_bgr &&
      old.light_dir_pattern == config_.light_dir_pattern && old.ambient == config_.ambient &&
      old.diffuse == config_.diffuse && old.exposure_scale == config_.exposure_scale &&
      old.background == config_.background && old.background_seed == config_.background_seed &&
      old.wall_photo == config_.wall_photo && old.floor_photo == config_.floor_photo &&
      patchesEqual(old.clutter_patches, config_.clutter_patches);
  if (!same) bakeTextures();
}

void Renderer::bakeTextures() {
  const double shade_front =
      config_.ambient + config_.diffuse * std::max(0.0, light_dir_pattern_.z());  // +z_P
  const double shade_floor =
      config_.ambient + config_.diffuse * std::max(0.0, -light_dir_pattern_.x());  // -x_P
  std::vector<ClutterRect> patches;
  for (const ClutterPatch& c : config_.clutter_patches)
    patches.push_back({c.centre_wall_m, c.size_m, c.bgr});
  // Without the room its tiles are never looked up; they stay zero.
  std::shared_ptr<const TextureSet> albedo;
  if (config_.background && (!config_.wall_photo || !config_.floor_photo))
    albedo = sharedRoomTextures(config_.background_seed, patches, kWallTileSizeM);
  // The photos stretched over a tile each (baked channel by channel below).
  cv::Mat wall_tile, floor_tile;
  if (config_.background && config_.wall_photo)
    cv::resize(*config_.wall_photo, wall_tile, cv::Size(kTile, kTile), 0, 0, cv::INTER_AREA);
  if (config_.background && config_.floor_photo)
    cv::resize(*config_.floor_photo, floor_tile, cv::Size(kTile, kTile), 0, 0, cv::INTER_AREA);
  std::array<std::uint16_t, 256> photo_level;  // photo DN -> albedo level
  for (int v = 0; v < 256; ++v)
    photo_level[v] =
        static_cast<std::uint16_t>(std::lround(srgbDecode(v / 255.0) * (kAlbedoLevels - 1)));
  const double e = config_.exposure_scale;
  for (int ch = 0; ch < 3; ++ch) {
    std::vector<std::uint8_t>& t = tex_[ch];
    t.resize(2 * static_cast<std::size_t>(kTile2) + 2);
    auto dn = [](double lin) {
      return static_cast<std::uint8_t>(std::lround(255.0 * srgbEncode(lin)));
    };
    // Albedo is quantised to 1/1024, so a 1024-entry table per tile makes baking cheap.
    std::array<std::uint8_t, kAlbedoLevels> wall_lut, floor_lut;
    for (int i = 0; i < kAlbedoLevels; ++i) {
      const double a = static_cast<double>(i) / (kAlbedoLevels - 1);
      wall_lut[i] = dn(a * shade_front * e);
      floor_lut[i] = dn(a * shade_floor * e);
    }
    // A photo's rows along the texel index's second coordinate b (y_P on the wall, z_P on the
    // floor), its columns along -a (the default rig's camera sees the wall's left to right),
    // its centre at texel (0, 0), i.e. behind the pattern's origin.
    auto bakePhoto = [&](const cv::Mat& tile, const std::array<std::uint8_t, kAlbedoLevels>& lut,
                         std::uint8_t* out) {
      std::array<std::uint8_t, 256> photo_dn;
      for (int v = 0; v < 256; ++v) photo_dn[v] = lut[photo_level[v]];
      constexpr int kHalf = kTile / 2;
      for (int r = 0; r < kTile; ++r) {
        const std::uint8_t* row = tile.ptr<std::uint8_t>(r) + ch;
        std::uint8_t* dst = out + static_cast<std::size_t>((r - kHalf) & kTileMask) * kTile;
        for (int c = 0; c < kTile; ++c) dst[(kHalf - 1 - c) & kTileMask] = photo_dn[row[3 * c]];
      }
    };
    if (config_.background) {
      if (config_.wall_photo) {
        bakePhoto(wall_tile, wall_lut, t.data());
      } else {
        const std::uint16_t* wall = albedo->wall[ch].data();
        for (std::int32_t i = 0; i < kTile2; ++i) t[i] = wall_lut[wall[i]];
      }
      if (config_.floor_photo) {
        bakePhoto(floor_tile, floor_lut, t.data() + kTile2);
      } else {
        const std::uint16_t* floor = albedo->floor[ch].data();
        for (std::int32_t i = 0; i < kTile2; ++i) t[kTile2 + i] = floor_lut[floor[i]];
      }
    } else {
      std::fill(t.begin(), t.begin() + 2 * kTile2, std::uint8_t{0});
    }
    t[kBoardCode] = dn(config_.board_bgr[ch] * shade_front * e);
    t[kVoidCode] = dn(config_.void_bgr[ch] * e);
  }
  baked_ = true;
}

float Renderer::encode(float linear) const {
  const float s = std::sqrt(std::clamp(linear, 0.0f, 1.0f)) * kEncodeLutSize;
  const int i = std::min(static_cast<int>(s), kEncodeLutSize - 1);
  const float f = s - static_cast<float>(i);
  return encode_lut_[i] + f * (encode_lut_[i + 1] - encode_lut_[i]);
}

// Pixel box of a sphere: the silhouette cone is sampled, taken to the normalised image
// plane (no distortion involved, so no fold-over), and the rows/columns whose rays fall in
// that box are found from the per-row/column ray ranges.
void Renderer::sphereBox(const Eigen::Vector3d& c, double r, SphereState* s) const {
  s->x0 = 0;
  s->x1 = -1;
  s->y0 = 0;
  s->y1 = -1;
  const double d = c.norm();
  if (!(d > r * 1.000001) || c.z() < -r) return;  // camera inside, or wholly behind
  const double sin_a = r / d, cos_a = std::sqrt(1.0 - sin_a * sin_a);
  const Eigen::Vector3d u = c / d;
  const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  bool crosses = false;
  constexpr int kN = 48;
  for (int k = 0; k < kN; ++k) {
    const double phi = 2.0 * kPi * k / kN;
    const Eigen::Vector3d dir = cos_a * u + sin_a * (std::cos(phi) * e1 + std::sin(phi) * e2);
    if (dir.z() < 1e-6) {
      crosses = true;
      break;
    }
    const double xn = dir.x() / dir.z(), yn = dir.y() / dir.z();
    x_lo = std::min(x_lo, xn);
    x_hi = std::max(x_hi, xn);
    y_lo = std::min(y_lo, yn);
    y_hi = std::max(y_hi, yn);
  }
  const int w = camera_.width_px, h = camera_.height_px;
  if (crosses) {
    s->x0 = 0;
    s->x1 = w - 1;
    s->y0 = 0;
    s->y1 = h - 1;
    return;
  }
  // Between samples the polygon undercuts the conic by < 1 - cos(pi / kN); pad for it and
  // for two pixels of edge band.
  const double pad_x = 0.01 * (x_hi - x_lo) + 2.5 / camera_.fx_px;
  const double pad_y = 0.01 * (y_hi - y_lo) + 2.5 / camera_.fy_px;
  x_lo -= pad_x;
  x_hi += pad_x;
  y_lo -= pad_y;
  y_hi += pad_y;
  int y0 = h, y1 = -1, x0 = w, x1 = -1;
  for (int y = 0; y < h; ++y)
    if (row_y_max_[y] >= y_lo && row_y_min_[y] <= y_hi) {
      y0 = std::min(y0, y);
      y1 = y;
    }
  for (int x = 0; x < w; ++x)
    if (col_x_max_[x] >= x_lo && col_x_min_[x] <= x_hi) {
      x0 = std::min(x0, x);
      x1 = x;
    }
  if (y1 < y0 || x1 < x0) return;
  s->x0 = x0;
  s->x1 = x1;
  s->y0 = y0;
  s->y1 = y1;
}

void Renderer::preparePose(const Eigen::Isometry3d& T_camera_pattern, PoseState* pose) const {
  const Eigen::Matrix3d R_cp = T_camera_pattern.linear();
  pose->R_pattern_camera = R_cp.transpose();
  pose->camera_pattern_m = -pose->R_pattern_camera * T_camera_pattern.translation();
  pose->light_camera = R_cp * light_dir_pattern_;
  const double r_ball = 0.5 * pattern_.ball_diameter_m;
  const double z_board = -r_ball;
  const Eigen::Vector3d& o = pose->camera_pattern_m;
  const int num_spheres = static_cast<int>(pose->spheres.size());
  for (int i = 0; i < num_spheres; ++i) {
    SphereState& s = pose->spheres[i];
    Eigen::Vector3d centre_p;
    Eigen::Vector3d bgr;
    double r;
    const bool hidden_pattern = i < 4 && !config_.show_pattern;
    if (i < 4) {
      centre_p = pattern_.markers_m[i];
      bgr = config_.ball_bgr;
      r = r_ball;
    } else {
      const Distractor& d = config_.distractors[i - 4];
      centre_p = d.centre_pattern_m;
      bgr = d.bgr;
      r = 0.5 * d.diameter_m;
    }
    s.centre_camera_m = T_camera_pattern * centre_p;
    s.radius_m = r;
    s.bgr_linear = bgr * config_.exposure_scale;
    const double d = s.centre_camera_m.norm();
    s.tangent_m = d > r ? std::sqrt(d * d - r * r) : 0.0;
    // The board hides a sphere only if the sphere reaches the far side of the board plane
    // as seen from the camera.
    const double cam_side = o.z() - z_board, sphere_side = centre_p.z() - z_board;
    s.board_can_occlude = (cam_side * sphere_side < 0.0) || std::abs(sphere_side) < r - 1e-9;
    const bool hidden_by_room =
        config_.background && (centre_p.z() < -config_.wall_distance_m - r ||
                               centre_p.x() > config_.floor_distance_m + r);
    sphereBox(s.centre_camera_m, r, &s);
    if (hidden_by_room || hidden_pattern) s.x1 = s.x0 - 1;
    // Pixels per radian at the silhouette: the mean image distance from the projected
    // centre to the silhouette over the cone's half angle.
    s.px_per_rad = camera_.fx_px;
    Eigen::Vector2d uc;
    if (s.x0 <= s.x1 && d > r && camera_.project(s.centre_camera_m, &uc)) {
      const double alpha = std::asin(r / d);
      const Eigen::Vector3d u = s.centre_camera_m / d;
      const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
      double sum = 0.0;
      int n = 0;
      for (int k = 0; k < 8; ++k) {
        const double phi = 2.0 * kPi * k / 8;
        const Eigen::Vector3d dir =
            std::cos(alpha) * u + std::sin(alpha) * (std::cos(phi) * e1 + std::sin(phi) * e2);
        Eigen::Vector2d uv;
        if (camera_.project(dir, &uv)) {
          sum += (uv - uc).norm();
          ++n;
        }
      }
      if (n > 0 && sum > 0.0) s.px_per_rad = sum / n / alpha;
    }
  }
  std::sort(pose->spheres.begin(), pose->spheres.end(),
            [](const SphereState& a, const SphereState& b) {
              const bool ea = a.x0 > a.x1, eb = b.x0 > b.x1;
              if (ea != eb) return eb;
              return a.centre_camera_m.squaredNorm() < b.centre_camera_m.squaredNorm();
            });
}

void Renderer::render(const Eigen::Isometry3d& T_camera_pattern, std::uint64_t frame_seed,
                      cv::Mat* image, RenderTruth* truth) {
  render(T_camera_pattern, T_camera_pattern, frame_seed, image, truth);
}

namespace {
Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& T_open, const Eigen::Isometry3d& T_close,
                                  double s) {
  // The camera moves through the scene: interpolate the camera's pose in P.
  const Eigen::Isometry3d A = T_open.inverse(), B = T_close.inverse();
  const Eigen::Quaterniond qa(A.linear()), qb(B.linear());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = qa.slerp(s, qb).normalized().toRotationMatrix();
  T.translation() = (1.0 - s) * A.translation() + s * B.translation();
  return T.inverse();
}
}  // namespace

void Renderer::render(const Eigen::Isometry3d& T_open, const Eigen::Isometry3d& T_close,
                      std::uint64_t frame_seed, cv::Mat* image, RenderTruth* truth) {
  assert(image);
  const int w = camera_.width_px, h = camera_.height_px;
  image->create(h, w, channels_ == 1 ? CV_8UC1 : CV_8UC3);
  // Blur samples where the image moves: about one per pixel of marker motion, at most
  // motion_blur_samples. A vehicle hovering still needs one, which keeps lockstep fast.
  const bool moving = !(T_open.matrix() == T_close.matrix());
  int num_samples = 1;
  if (moving && config_.motion_blur_samples > 1) {
    double motion_px = 0;
    for (const Eigen::Vector3d& m : pattern_.markers_m) {
      Eigen::Vector2d a, b;
      if (camera_.project(T_open * m, &a) && camera_.project(T_close * m, &b))
        motion_px = std::max(motion_px, (a - b).norm());
      else
        motion_px = 1e9;
    }
    num_samples = std::clamp(static_cast<int>(std::ceil(motion_px / kBlurSampleSpacingPx)), 1,
                             config_.motion_blur_samples);
  }
  const Eigen::Isometry3d T_mid = moving ? interpolatePose(T_open, T_close, 0.5) : T_open;
  if (num_samples == 1) {
    preparePose(T_mid, &blur_poses_[0]);
    for (int y = 0; y < h; ++y) {
      renderRow(blur_poses_[0], y, false, row_values_.data());
      finishRow(y, row_values_.data(), frame_seed, image->ptr<std::uint8_t>(y));
    }
  } else {
    for (int k = 0; k < num_samples; ++k)
      preparePose(interpolatePose(T_open, T_close, (k + 0.5) / num_samples), &blur_poses_[k]);
    const int n = w * channels_;
    const float inv = 1.0f / static_cast<float>(num_samples);
    for (int y = 0; y < h; ++y) {
      std::fill(row_accum_.begin(), row_accum_.begin() + n, 0.0f);
      for (int k = 0; k < num_samples; ++k) {
        renderRow(blur_poses_[k], y, true, row_values_.data());
        for (int i = 0; i < n; ++i) row_accum_[i] += row_values_[i];
      }
      for (int i = 0; i < n; ++i) row_values_[i] = encode(row_accum_[i] * inv);
      finishRow(y, row_values_.data(), frame_seed, image->ptr<std::uint8_t>(y));
    }
  }
  if (truth) *truth = truthFor(T_mid);
}

RenderTruth Renderer::truthFor(const Eigen::Isometry3d& T_camera_pattern) const {
  RenderTruth t;
  t.T_camera_pattern = T_camera_pattern;
  const double r = 0.5 * pattern_.ball_diameter_m;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d c = T_camera_pattern * pattern_.markers_m[i];
    Eigen::Vector2d uv;
    t.marker_visible[i] = false;
    t.marker_radius_px[i] = 0.0;
    if (!camera_.project(c, &uv)) {
      t.marker_px[i] = Eigen::Vector2d(nan, nan);
      continue;
    }
    t.marker_px[i] = uv;
    t.marker_visible[i] = uv.x() >= -0.5 && uv.x() < camera_.width_px - 0.5 && uv.y() >= -0.5 &&
                          uv.y() < camera_.height_px - 0.5;
    const double d = c.norm();
    if (d <= r) continue;
    const double alpha = std::asin(r / d);
    const Eigen::Vector3d u = c / d;
    const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
    double sum = 0.0;
    int n = 0;
    for (int k = 0; k < 16; ++k) {
      const double phi = 2.0 * kPi * k / 16;
      const Eigen::Vector3d dir =
          std::cos(alpha) * u + std::sin(alpha) * (std::cos(phi) * e1 + std::sin(phi) * e2);
      Eigen::Vector2d p;
      if (camera_.project(dir, &p)) {
        sum += (p - uv).norm();
        ++n;
      }
    }
    t.marker_radius_px[i] = n > 0 ? sum / n : 0.0;
  }
  return t;
}

void Renderer::renderRow(const PoseState& pose, int y, bool linear_out, float* out) {
  const int w = camera_.width_px;
  const std::size_t row0 = static_cast<std::size_t>(y) * w;
  PlaneParams p;
  for (int i = 0; i < 9; ++i) p.m[i] = static_cast<float>(pose.R_pattern_camera(i / 3, i % 3));
  const Eigen::Vector3d& o = pose.camera_pattern_m;
  const double r_ball = 0.5 * pattern_.ball_diameter_m;
  const double z_board = -r_ball, z_wall = -config_.wall_distance_m;
  const double x_floor = config_.floor_distance_m;
  p.ox = static_cast<float>(o.x());
  p.oy = static_cast<float>(o.y());
  p.oz = static_cast<float>(o.z());
  p.kb = static_cast<float>(z_board - o.z());
  p.kw = static_cast<float>(z_wall - o.z());
  p.kf = static_cast<float>(x_floor - o.x());
  p.zw = static_cast<float>(z_wall);
  p.xf = static_cast<float>(x_floor);
  double bx0 = 1e9, bx1 = -1e9, by0 = 1e9, by1 = -1e9;
  for (const Eigen::Vector3d& m : pattern_.markers_m) {
    bx0 = std::min(bx0, m.x());
    bx1 = std::max(bx1, m.x());
    by0 = std::min(by0, m.y());
    by1 = std::max(by1, m.y());
  }
  const double margin = config_.board_margin_m;
  p.bx0 = static_cast<float>(bx0 - margin);
  p.bx1 = static_cast<float>(bx1 + margin);
  p.by0 = static_cast<float>(by0 - margin);
  p.by1 = static_cast<float>(by1 + margin);
  if (!config_.show_pattern) p.bx1 = p.bx0 - 1.0f;  // an empty board rectangle
  p.texels_per_m = static_cast<float>(kTile / kWallTileSizeM);

  std::int32_t* code = row_code_.data();
  planeCodes(&ray_x_[row0], &ray_y_[row0], w, p, config_.background, code);

  if (channels_ == 1) {
    const std::uint8_t* te = tex_[std::max(0, bayerChannel(config_.format, 0, y))].data();
    const std::uint8_t* to = tex_[std::max(0, bayerChannel(config_.format, 1, y))].data();
    if (linear_out) {
      for (int x = 0; x < w; ++x) out[x] = decode_lut_[((x & 1) ? to : te)[code[x]]];
    } else {
      int x = 0;
      for (; x + 1 < w; x += 2) {
        out[x] = te[code[x]];
        out[x + 1] = to[code[x + 1]];
      }
      if (x < w) out[x] = te[code[x]];
    }
  } else {
    const std::uint8_t *tb = tex_[0].data(), *tg = tex_[1].data(), *tr = tex_[2].data();
    for (int x = 0; x < w; ++x) {
      const std::int32_t c = code[x];
      if (linear_out) {
        out[3 * x] = decode_lut_[tb[c]];
        out[3 * x + 1] = decode_lut_[tg[c]];
        out[3 * x + 2] = decode_lut_[tr[c]];
      } else {
        out[3 * x] = tb[c];
        out[3 * x + 1] = tg[c];
        out[3 * x + 2] = tr[c];
      }
    }
  }

  // Spheres: only their boxes. Each pixel is shaded once with every sphere whose box holds
  // it (near to far), so overlapping spheres composite correctly.
  active_.clear();
  for (int i = 0; i < static_cast<int>(pose.spheres.size()); ++i) {
    const SphereState& s = pose.spheres[i];
    if (s.x0 > s.x1) break;  // culled ones are sorted last
    if (y >= s.y0 && y <= s.y1) active_.push_back(i);
  }
  if (active_.empty()) return;
  int cand[64];
  const int num_active = static_cast<int>(active_.size());
  for (int a = 0; a < num_active; ++a) {
    const SphereState& s = pose.spheres[active_[a]];
    for (int x = s.x0; x <= s.x1; ++x) {
      bool done = false;
      for (int b = 0; b < a && !done; ++b) {
        const SphereState& q = pose.spheres[active_[b]];
        done = x >= q.x0 && x <= q.x1;
      }
      if (done) continue;
      int num_cand = 0;
      for (int b = a; b < num_active && num_cand < 64; ++b) {
        const SphereState& q = pose.spheres[active_[b]];
        if (x >= q.x0 && x <= q.x1) cand[num_cand++] = active_[b];
      }
      shadePixel(pose, cand, num_cand, x, y, linear_out, out + channels_ * x);
    }
  }
}

void Renderer::shadePixel(const PoseState& pose, const int* cand, int num_cand, int x, int y,
                          bool linear_out, float* px) const {
  const int w = camera_.width_px, h = camera_.height_px;
  const std::size_t i = static_cast<std::size_t>(y) * w + x;
  const Eigen::Vector3d ray(ray_x_[i], ray_y_[i], 1.0);
  const double r_board = 0.5 * pattern_.ball_diameter_m;

  // Signed distance (pixels, > 0 outside) of a unit ray from a sphere's silhouette: the
  // perpendicular distance of the centre from the ray against the radius, as an angle.
  auto edgeDistancePx = [](const SphereState& s, const Eigen::Vector3d& d) {
    const double along = d.dot(s.centre_camera_m);
    if (along <= 0.0) return 1e9;
    const double perp = d.cross(s.centre_camera_m).norm();
    return (perp - s.radius_m) / std::max(s.tangent_m, 1e-12) * s.px_per_rad;
  };
  auto boardHides = [&](const SphereState& s, const Eigen::Vector3d& d) {
    if (!s.board_can_occlude || !config_.show_pattern) return false;
    const Eigen::Vector3d dp = pose.R_pattern_camera * d;
    const Eigen::Vector3d& o = pose.camera_pattern_m;
    const double t_board = (-r_board - o.z()) / dp.z();
    if (!(t_board > 0.0)) return false;
    const Eigen::Vector3d hit = o + t_board * dp;
    double bx0 = 1e9, bx1 = -1e9, by0 = 1e9, by1 = -1e9;
    for (const Eigen::Vector3d& m : pattern_.markers_m) {
      bx0 = std::min(bx0, m.x());
      bx1 = std::max(bx1, m.x());
      by0 = std::min(by0, m.y());
      by1 = std::max(by1, m.y());
    }
    const double mg = config_.board_margin_m;
    if (hit.x() < bx0 - mg || hit.x() > bx1 + mg || hit.y() < by0 - mg || hit.y() > by1 + mg)
      return false;
    return t_board < d.dot(s.centre_camera_m);
  };
  const int ch0 = channels_ == 1 ? std::max(0, bayerChannel(config_.format, x, y)) : 0;
  // Lambert shade times reflectance, for the channels this pixel stores.
  auto shade = [&](const SphereState& s, const Eigen::Vector3d& d, double* col) {
    const double along = d.dot(s.centre_camera_m);
    const double perp2 = d.cross(s.centre_camera_m).squaredNorm();
    const double half = std::sqrt(std::max(0.0, s.radius_m * s.radius_m - perp2));
    const Eigen::Vector3d normal = ((along - half) * d - s.centre_camera_m) / s.radius_m;
    const double k =
        config_.ambient + config_.diffuse * std::max(0.0, normal.dot(pose.light_camera));
    for (int c = 0; c < channels_; ++c) col[c] = k * s.bgr_linear[ch0 + c];
  };

  const Eigen::Vector3d d0 = ray.normalized();
  // Band around the silhouette that needs supersampling: the pixel's half diagonal, plus
  // the sub-cell ramp, plus slack for the approximate pixel scale.
  const int n = config_.edge_supersampling;
  const double band = 0.75 + 0.5 / n + 0.25;
  int first = -1;
  double first_dist = 0.0;
  for (int k = 0; k < num_cand; ++k) {
    const double dist = edgeDistancePx(pose.spheres[cand[k]], d0);
    if (dist < band) {
      first = k;
      first_dist = dist;
      break;
    }
  }
  if (first < 0) return;

  double bg[3];
  for (int c = 0; c < channels_; ++c)
    bg[c] = linear_out ? px[c] : decode_lut_[static_cast<int>(px[c])];
  double result[3] = {0.0, 0.0, 0.0};
  const SphereState& s_first = pose.spheres[cand[first]];
  if (first_dist < -band && !boardHides(s_first, d0)) {
    shade(s_first, d0, result);
  } else {
    // Sub-cell rays by a first-order expansion of the bearing table (exact without
    // distortion; the table is smooth, so the error is far below a sub-pixel).
    const int xl = std::max(x - 1, 0), xr = std::min(x + 1, w - 1);
    const int yu = std::max(y - 1, 0), yd = std::min(y + 1, h - 1);
    const std::size_t il = static_cast<std::size_t>(y) * w + xl;
    const std::size_t ir = static_cast<std::size_t>(y) * w + xr;
    const std::size_t iu = static_cast<std::size_t>(yu) * w + x;
    const std::size_t id = static_cast<std::size_t>(yd) * w + x;
    const double su = xr > xl ? 1.0 / (xr - xl) : 0.0, sv = yd > yu ? 1.0 / (yd - yu) : 0.0;
    const Eigen::Vector3d du((ray_x_[ir] - ray_x_[il]) * su, (ray_y_[ir] - ray_y_[il]) * su, 0.0);
    const Eigen::Vector3d dv((ray_x_[id] - ray_x_[iu]) * sv, (ray_y_[id] - ray_y_[iu]) * sv, 0.0);
    double remaining_sum = 0.0;
    for (int sy = 0; sy < n; ++sy) {
      for (int sx = 0; sx < n; ++sx) {
        const double ou = (sx + 0.5) / n - 0.5, ov = (sy + 0.5) / n - 0.5;
        const Eigen::Vector3d d = (ray + ou * du + ov * dv).normalized();
        double remaining = 1.0;
        for (int k = first; k < num_cand && remaining > 0.0; ++k) {
          const SphereState& s = pose.spheres[cand[k]];
          // Sub-cell coverage from the signed distance: a ramp one sub-cell wide, which
          // integrates a straight edge exactly whatever its angle's effect on the slope.
          const double cov = std::clamp(0.5 - edgeDistancePx(s, d) * n, 0.0, 1.0);
          if (cov <= 0.0 || boardHides(s, d)) continue;
          double col[3];
          shade(s, d, col);
          for (int c = 0; c < channels_; ++c) result[c] += remaining * cov * col[c];
          remaining *= 1.0 - cov;
        }
        remaining_sum += remaining;
      }
    }
    const double inv = 1.0 / (n * n);
    for (int c = 0; c < channels_; ++c) result[c] = result[c] * inv + remaining_sum * inv * bg[c];
  }
  for (int c = 0; c < channels_; ++c)
    px[c] = linear_out ? static_cast<float>(result[c]) : encode(static_cast<float>(result[c]));
}

void Renderer::finishRow(int y, const float* __restrict values, std::uint64_t frame_seed,
                         std::uint8_t* __restrict out_row) const {
  const int n = camera_.width_px * channels_;
  if (!config_.noise) {
    for (int i = 0; i < n; ++i) {
      const float v = std::clamp(values[i], 0.0f, 255.0f);
      out_row[i] = static_cast<std::uint8_t>(static_cast<int>(v + 0.5f));
    }
    return;
  }
  // A seeded offset per row into the normal table: cheap, deterministic, and different
  // frames and rows see different stretches of it.
  const std::uint64_t hsh =
      splitmix64(frame_seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(y));
  const std::size_t span = normals_.size() - static_cast<std::size_t>(n);
  const float* __restrict noise = normals_.data() + (hsh % span);
  addNoise(values, noise, n, static_cast<float>(1.0 / config_.shot_noise_gain_e_per_dn),
           static_cast<float>(config_.read_noise_dn * config_.read_noise_dn), out_row);
}

void mosaic(const cv::Mat& bgr, PixelFormat format, cv::Mat* raw) {
  assert(bgr.type() == CV_8UC3 && isBayer(format) && raw);
  raw->create(bgr.rows, bgr.cols, CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) {
    const std::uint8_t* src = bgr.ptr<std::uint8_t>(y);
    std::uint8_t* dst = raw->ptr<std::uint8_t>(y);
    const int c0 = std::max(0, bayerChannel(format, 0, y));
    const int c1 = std::max(0, bayerChannel(format, 1, y));
    for (int x = 0; x < bgr.cols; ++x) dst[x] = src[3 * x + ((x & 1) ? c1 : c0)];
  }
}

Eigen::Isometry3d cameraFromVehicle(const Eigen::Isometry3d& T_world_body, const CameraMount& mount,
                                    const PatternPlacement& placement) {
  const Eigen::Isometry3d T_world_camera = T_world_body * mount.T_body_camera();
  return T_world_camera.inverse() * placement.T_world_pattern();
}

}  // namespace pingpose::sim
