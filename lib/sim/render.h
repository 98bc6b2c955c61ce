// CPU ray casting of a World through a CameraModel: colour with anti-aliasing (shared
// pixel corners, quincunx or a sub-pixel grid), exposure/gain changes, vignetting and
// sensor noise, depth, and motion blur (the mean of renders at sub-frame poses across
// the exposure).
//
// Rays: CameraModel::Unproject of each sub-pixel position (so pinhole, radtan and
// equidistant images are rendered distorted, as a real camera records them),
// precomputed once per camera in CameraRays with per-tile culling cones. Tiles are
// rendered in parallel with TBB when available; every noise value is a hash of (key,
// pixel, channel), so images are byte-identical for any thread count.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/se3.h"
#include "sensors/camera.h"
#include "sim/world.h"
#include "util/options.h"

namespace inspectmap::sim {

struct RenderOptions {
  // Anti-aliasing. "corners" (default): the four pixel corners, 1/4 each, shared with
  // the neighbours: 4 samples for ~1 shaded ray per pixel (a tent filter of 1 px radius),
  // plus an unshaded centre ray where depth is wanted. "quincunx": the pixel centre
  // (weight 1/2) and the four corners (1/8 each): 5 samples for ~2 shaded rays per
  // pixel, sharper, half the speed. "grid": supersampling^2 sub-pixels (box filter;
  // 1 = one ray per pixel, no anti-aliasing).
  std::string pattern = "corners";
  int supersampling = 2;            // grid: sub-samples per pixel per axis (2 = 2x2)
  double brightness = 1.0;          // global gain on the albedo
  double gamma = 2.2;               // encoding gamma (DN = 255 * x^(1/gamma))
  double read_noise_dn = 1.5;       // read noise std [DN, 8-bit]
  double shot_noise = 0.25;         // shot noise: std = shot_noise * sqrt(DN) [DN]
  double vignetting = 0.35;         // relative darkening at the image corners (0 = none)
  double exposure_amplitude = 0.2;  // relative auto-exposure swing (0 = constant)
  double exposure_period_s = 7.0;   // period of the exposure swing [s]
  double max_range_m = 100.0;       // rays end here (background) [m]

  void Visit(OptionVisitor& v);
  void Check() const;
  // Exposure gain at t [s] since the start (1 + amplitude * smooth pseudo-random swing).
  double GainAt(double t_s) const;
};

// Precomputed unit ray directions (camera frame) of a camera's sub-pixels and pixel
// centres, and the vignetting factor of each pixel.
//
// Every ray starts at the camera centre, so the image is cut into tiles of kTile x
// kTile pixels, each with a cone (four planes through the centre) that holds all of
// its rays; per frame, each tile keeps only the primitives inside its cone
// (World::CollectInCone) and its rays test just those, nearest first.
struct CameraRays {
  static constexpr int kTile = 16;  // tile size [px]
  struct Tile {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // pixels [x0, x1) x [y0, y1)
    bool cone = false;                   // false: the rays use the full BVH walk
    Eigen::Vector3d plane[4];            // camera frame, inward unit normals
  };
  int width = 0, height = 0, supersampling = 1;
  std::vector<Eigen::Vector3f> sub;     // grid, ss > 1: (y * ss + j) * (width * ss) + x * ss + i
  std::vector<Eigen::Vector3f> corner;  // quincunx: y * (width + 1) + x, pixel (x-0.5, y-0.5)
  std::vector<Eigen::Vector3f> centre;  // y * width + x
  std::vector<float> vignette;          // y * width + x
  int tiles_x = 0, tiles_y = 0;
  std::vector<Tile> tiles;              // ty * tiles_x + tx
};
CameraRays MakeCameraRays(const CameraModel& camera, const RenderOptions& options);

// One rendered image: 8-bit interleaved RGB and depth along the optical axis [m]
// (0 = no surface within max_range_m).
struct Frame {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;    // 3 * width * height
  std::vector<float> depth_m;  // width * height (empty unless requested)
  // BT.601 grey of pixel (x, y).
  uint8_t Gray(int x, int y) const { return GrayOf(&rgb[3 * (static_cast<size_t>(y) * width + x)]); }
  // The grey of width * height pixels into out[0..width * height).
  void GrayImage(uint8_t* out) const;
  // round(0.299 r + 0.587 g + 0.114 b) in integers, of the RGB triple at p.
  static uint8_t GrayOf(const uint8_t* p) {
    return static_cast<uint8_t>((299u * p[0] + 587u * p[1] + 114u * p[2] + 500u) / 1000u);
  }
};

// Renders `world` seen from `world_from_camera` at exposure `gain`. `noise` off gives
// the noise-free image; `noise_key` selects the noise realisation.
void RenderFrame(const World& world, const CameraRays& rays, const SE3& world_from_camera,
                 double gain, const RenderOptions& options, bool noise, uint64_t noise_key,
                 bool want_depth, Frame* out);
// Motion blur: the same, averaging the linear colour (before gain, vignetting, gamma
// and noise) of one render per pose in `world_from_camera_samples` (sub-frame poses
// across the exposure; one pose = no blur). Depth comes from the middle pose
// (index size / 2). Throws UsageError if the list is empty.
void RenderFrame(const World& world, const CameraRays& rays,
                 const std::vector<SE3>& world_from_camera_samples, double gain,
                 const RenderOptions& options, bool noise, uint64_t noise_key, bool want_depth,
                 Frame* out);

}  // namespace inspectmap::sim
