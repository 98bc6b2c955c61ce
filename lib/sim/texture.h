// Procedural textures of the simulated worlds.
//
// A texture maps surface coordinates (u, v) [m] (along the surface, see world.h) to a
// linear RGB albedo in [0, 1]. Every type has structure at several scales (a coarse
// layout, edges, and fine value noise on top) so no surface is textureless; all
// randomness is a hash of (seed, cell), so a texture is deterministic per seed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace inspectmap::sim {

enum class TextureType {
  kNoise,    // fractal value noise between color and color2 (concrete, plaster)
  kBricks,   // running-bond bricks (0.24 x 0.075 m x scale) with mortar joints
  kPanels,   // wall/ceiling panels (1.2 x 0.6 m x scale), dark seams, screws
  kTiles,    // square floor tiles (0.4 m x scale) with grout, per-tile shade, speckle
  kPoster,   // sign/poster on `size`: frame, title block, lines of text-like blocks
  kDoor,     // door on `size`: strong frame edges, inset panels, handle, kick plate
  kStripes,  // cables / pipes / tray rails: parallel bands of varied width along u
  kChecker,  // checkerboard of `scale` [m] squares (calibration-like)
  kWood,     // desk top: wavy grain along u
  kImage,    // an image file tiled over the surface, one tile `scale` [m] wide
};

// "noise", "bricks", "panels", "tiles", "poster", "door", "stripes", "checker", "wood";
// throws InputError on anything else.
TextureType TextureTypeFromString(const std::string& name);
std::string ToString(TextureType type);

// A decoded image for kImage textures: linear RGB (0..1), row 0 at the top.
struct TextureImage {
  int width = 0, height = 0;
  std::vector<Eigen::Vector3f> linear;  // y * width + x
};
// Reads an image file (any format cv::imread reads; 8-bit sRGB-like, linearised with
// gamma 2.2, matching the renderer's default encoding). Throws InputError naming the
// file if it is missing or unreadable.
std::shared_ptr<const TextureImage> LoadTextureImage(const std::filesystem::path& path);

struct Texture {
  TextureType type = TextureType::kNoise;
  double scale = 1.0;                           // multiplies the type's sizes
  Eigen::Vector3f color{0.6f, 0.6f, 0.6f};      // main albedo (linear RGB 0..1)
  Eigen::Vector3f color2{0.25f, 0.25f, 0.25f};  // second albedo (joints, ink, ...)
  Eigen::Vector2d size{1.0, 2.0};               // extent for poster/door [m]
  double detail = 0.12;                         // fine-noise amplitude (0..1)
  uint64_t seed = 1;                            // texture instance
  // kImage: the image (bilinear, repeating), `scale` [m] wide per tile, the height
  // following its aspect ratio; image up = surface +v.
  std::shared_ptr<const TextureImage> image;

  // Albedo at surface coordinates (u, v) [m].
  Eigen::Vector3f Evaluate(double u, double v) const;
};

// Smooth value noise in [0, 1] at (x, y) (lattice spacing 1), and its fractal sum
// over `octaves` octaves (halving amplitude, doubling frequency).
float ValueNoise(double x, double y, uint64_t seed);
float FractalNoise(double x, double y, uint64_t seed, int octaves);

}  // namespace inspectmap::sim
