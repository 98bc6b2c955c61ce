// Procedural textures of the simulated worlds.
//
// A texture maps surface coordinates (u, v) [m] (along the surface, see world.h) to a
// linear RGB albedo in [0, 1]. Every type has structure at several scales (a coarse
// layout, edges, and fine value noise on top) so no surface is textureless; all
// randomness is a hash of (seed, cell), so a texture is deterministic per seed.
//
// Speed (the renderer evaluates ~700k samples per 752x480 frame): the value-noise
// lattice values are precomputed per primitive at world load (LatticeTable, 2 bytes a
// value) and, where a sample falls outside a table, cached per noise layer
// (NoiseCache); both return exactly the hashed values.
#pragma once

#include <Eigen/Core>
#include <climits>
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

// The lattice values of the last value-noise cell of each noise layer: neighbouring
// samples mostly fall in the same cell (or the next one, which shares two corners),
// so most ValueNoise calls skip some or all of their four hashes. Slots are indexed
// by layer (detail, octave, ...) and three bits of the texture seed. Results are
// identical with and without it. Not thread-safe: one per thread (or task).
struct NoiseCache {
  struct Slot {
    uint64_t seed = 0;
    int64_t i = INT64_MIN, j = INT64_MIN;
    float value[4] = {0, 0, 0, 0};  // lattice (i, j), (i+1, j), (i, j+1), (i+1, j+1)
  };
  static constexpr int kLayers = 8, kWays = 8;
  Slot slots[kLayers * kWays];
};

// The lattice values of a texture's value-noise layers over the surface it covers,
// computed once (World::Build, Texture::BuildTables) so that rendering reads them
// instead of hashing; they are the same values, so images are identical with and
// without tables. Outside the table (or without one) the hashes are computed.
struct LatticeTable {
  uint64_t seed = 0;       // the layer's hash seed
  int64_t i0 = 0, j0 = 0;  // first lattice cell
  int64_t w = 0, h = 0;    // cells per row, rows (0: no table)
  std::vector<uint16_t> value;  // (j - j0) * w + (i - i0); value = bits / 65536
};
struct LatticeTables {
  static constexpr int kLayers = 8;  // as NoiseCache: detail, octaves, speck
  LatticeTable layer[kLayers];
  // Every layer Evaluate reads, as one batch of lanes evaluated together in single
  // precision (when each has a table): lane l reads its table at the cell coordinates
  // x = u * fx[l] - ox[l], y = v * fy[l] - oy[l] (from the table's first cell) and adds
  // its value times wa[l] to the texture's base noise, times wb[l] to its fine detail.
  // Lanes past `lanes` (a multiple of 4) are unused; `lanes` = 0: no batch. It differs
  // from the double-precision path by < 1e-3 in value (coordinates rounded to float).
  struct Batch {
    int lanes = 0;
    float fx[kLayers], fy[kLayers], ox[kLayers], oy[kLayers], xmax[kLayers], ymax[kLayers];
    float wa[kLayers], wb[kLayers];
    int32_t w[kLayers];
    const uint16_t* data[kLayers];  // into layer[].value (so not copyable)
  } batch;
  double inv_scale = 1;  // 1 / Texture::scale
  LatticeTables() = default;
  LatticeTables(const LatticeTables&) = delete;
  LatticeTables& operator=(const LatticeTables&) = delete;
  size_t entries() const;  // lattice values held
  size_t bytes() const { return entries() * sizeof(uint16_t); }
};

// A linear RGB colour as a plain struct: returned in registers (an Eigen::Vector3f
// goes through memory), for the renderer's inner loop.
struct Rgb {
  float r, g, b;
};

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

  // Precomputed lattice values for u in [u0, u1], v in [v0, v1] [m] (see
  // LatticeTable); a layer needing more than `max_entries` values is left out.
  std::shared_ptr<const LatticeTables> tables;

  // Albedo at surface coordinates (u, v) [m]; `cache` (optional) only saves time.
  Rgb Albedo(double u, double v, NoiseCache* cache = nullptr) const;
  Eigen::Vector3f Evaluate(double u, double v, NoiseCache* cache = nullptr) const {
    const Rgb c = Albedo(u, v, cache);
    return {c.r, c.g, c.b};
  }
  // Fills `tables` for surface coordinates in [u0, u1] x [v0, v1] [m].
  void BuildTables(double u0, double u1, double v0, double v1, size_t max_entries);
};

// Smooth value noise in [0, 1] at (x, y) (lattice spacing 1), and its fractal sum
// over `octaves` octaves (halving amplitude, doubling frequency). `cache` (optional)
// only saves time.
float ValueNoise(double x, double y, uint64_t seed, NoiseCache* cache = nullptr);
float FractalNoise(double x, double y, uint64_t seed, int octaves, NoiseCache* cache = nullptr);

}  // namespace inspectmap::sim
