#include "sim/texture.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim/random.h"
#include "util/error.h"

namespace inspectmap::sim {
namespace {

constexpr const char* kNames[] = {"noise", "bricks",  "panels",  "tiles", "poster",
                                  "door",  "stripes", "checker", "wood",  "image"};

float CellRandom(int64_t i, int64_t j, uint64_t seed) {
  // One mix per lattice cell (this is the renderer's inner loop).
  const uint64_t h =
      Mix64(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(i) * 0xC2B2AE3D27D4EB4Full +
            static_cast<uint64_t>(j) * 0x165667B19E3779F9ull);
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}
float Smooth(float t) { return t * t * (3.0f - 2.0f * t); }
// 1 inside a joint of half-width w around integer lines of x, 0 elsewhere (soft edge).
float Joint(double x, double w) {
  const double d = std::abs(x - std::round(x));
  return d < w ? 1.0f : 0.0f;
}
Eigen::Vector3f Mix(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float t) {
  return a + (b - a) * t;
}
bool InRect(double u, double v, double u0, double v0, double u1, double v1) {
  return u >= u0 && u <= u1 && v >= v0 && v <= v1;
}

}  // namespace

TextureType TextureTypeFromString(const std::string& name) {
  for (int i = 0; i < 10; ++i)
    if (name == kNames[i]) return static_cast<TextureType>(i);
  throw InputError("unknown texture type '" + name +
                   "' (noise, bricks, panels, tiles, poster, door, stripes, checker, wood, image)");
}
std::string ToString(TextureType type) { return kNames[static_cast<int>(type)]; }

float ValueNoise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto i = static_cast<int64_t>(fx), j = static_cast<int64_t>(fy);
  const float tx = Smooth(static_cast<float>(x - fx)), ty = Smooth(static_cast<float>(y - fy));
  const float a = CellRandom(i, j, seed), b = CellRandom(i + 1, j, seed);
  const float c = CellRandom(i, j + 1, seed), d = CellRandom(i + 1, j + 1, seed);
  return (a + (b - a) * tx) * (1 - ty) + (c + (d - c) * tx) * ty;
}

float FractalNoise(double x, double y, uint64_t seed, int octaves) {
  float sum = 0, amp = 0.5f, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * ValueNoise(x, y, seed + 7919 * o);
    norm += amp;
    amp *= 0.5f;
    x *= 2.03;
    y *= 2.03;
  }
  return sum / norm;
}

Eigen::Vector3f Texture::Evaluate(double u, double v) const {
  const double s = scale;
  Eigen::Vector3f c = color;
  switch (type) {
    case TextureType::kNoise: {
      const float n = FractalNoise(u / (0.5 * s), v / (0.5 * s), seed, 5);
      c = Mix(color2, color, std::clamp((n - 0.2f) * 1.6f, 0.0f, 1.0f));
      break;
    }
    case TextureType::kBricks: {
      const double bw = 0.24 * s, bh = 0.075 * s;
      const double row = std::floor(v / bh);
      const double uu = u / bw + (static_cast<int64_t>(row) % 2 ? 0.5 : 0.0);
      const float shade = 0.75f + 0.5f * CellRandom(static_cast<int64_t>(std::floor(uu)),
                                                    static_cast<int64_t>(row), seed);
      c = color * shade;
      if (Joint(v / bh, 0.08) > 0 || Joint(uu, 0.03) > 0) c = color2;
      break;
    }
    case TextureType::kPanels: {
      const double pw = 1.2 * s, ph = 0.6 * s;
      const double pu = u / pw, pv = v / ph;
      const float shade = 0.85f + 0.3f * CellRandom(static_cast<int64_t>(std::floor(pu)),
                                                    static_cast<int64_t>(std::floor(pv)), seed);
      c = color * shade;
      const double fu = pu - std::floor(pu), fv = pv - std::floor(pv);
      // Screws near the four corners.
      const double su = std::min(fu, 1 - fu) * pw, sv = std::min(fv, 1 - fv) * ph;
      if (std::hypot(su - 0.04 * s, sv - 0.04 * s) < 0.012 * s) c = color2;
      if (Joint(pu, 0.006 / s) > 0 || Joint(pv, 0.012 / s) > 0) c = color2 * 0.6f;
      break;
    }
    case TextureType::kTiles: {
      const double t = 0.4 * s;
      const float shade = 0.8f + 0.4f * CellRandom(static_cast<int64_t>(std::floor(u / t)),
                                                   static_cast<int64_t>(std::floor(v / t)), seed);
      const float speck = ValueNoise(u / (0.015 * s), v / (0.015 * s), seed + 3);
      c = color * (shade * (0.85f + 0.3f * speck));
      if (Joint(u / t, 0.015) > 0 || Joint(v / t, 0.015) > 0) c = color2;
      break;
    }
    case TextureType::kPoster: {
      const double w = size.x(), h = size.y();
      const double bu = u / w, bv = v / h;  // 0..1 over the poster
      c = color;
      if (bu < 0.03 || bu > 0.97 || bv < 0.03 || bv > 0.97) {
        c = color2 * 0.5f;  // frame
      } else if (bv > 0.78 && bv < 0.92 && bu > 0.08 &&
                 bu < 0.08 + 0.8 * (0.5 + 0.5 * CellRandom(0, 0, seed))) {
        c = color2;  // title block
      } else if (bv > 0.1 && bv < 0.72 && bu > 0.08 && bu < 0.92) {
        // Lines of "words": blocks of random length separated by gaps.
        const double line_h = 0.05;
        const double lv = (bv - 0.1) / line_h;
        const auto line = static_cast<int64_t>(std::floor(lv));
        if (lv - std::floor(lv) < 0.6) {
          const double wu = (bu - 0.08) * 14.0;
          const auto word = static_cast<int64_t>(std::floor(wu));
          const float len = 0.45f + 0.5f * CellRandom(word, line, seed + 11);
          const bool line_end = bu > 0.5 + 0.42 * CellRandom(line, 99, seed);
          if (wu - std::floor(wu) < len && !line_end) c = color2;
        }
        // A picture block on some posters.
        if (CellRandom(5, 5, seed) > 0.5 && InRect(bu, bv, 0.55, 0.35, 0.9, 0.7)) {
          const float n = FractalNoise(u * 20.0, v * 20.0, seed + 5, 3);
          c = Mix(color2, Eigen::Vector3f(0.8f, 0.5f, 0.2f), n);
        }
      }
      break;
    }
    case TextureType::kDoor: {
      const double w = size.x(), h = size.y();
      const double fw = 0.08 * s;  // frame width [m]
      c = color;
      if (u < fw || u > w - fw || v > h - fw) {
        c = color2;  // frame
      } else if (InRect(u, v, w - fw - 0.14, 0.95, w - fw - 0.06, 1.1)) {
        c = Eigen::Vector3f(0.85f, 0.85f, 0.8f);  // handle
      } else if (v < 0.25) {
        c = color * 0.6f;  // kick plate
      } else if (InRect(u, v, fw + 0.12, 1.25, w - fw - 0.12, h - fw - 0.15)) {
        const bool edge = u < fw + 0.14 || u > w - fw - 0.14 || v < 1.27 || v > h - fw - 0.17;
        c = edge ? color * 0.7f : color * 1.1f;  // upper inset panel (a window look)
      } else if (InRect(u, v, w * 0.3, 1.6, w * 0.7, 1.75)) {
        c = color2 * 0.8f;  // door sign
      }
      break;
    }
    case TextureType::kStripes: {
      const double band = 0.05 * s;
      const double b = v / band;
      const auto k = static_cast<int64_t>(std::floor(b));
      const float r = CellRandom(k, 0, seed);
      const double f = b - std::floor(b);
      c = r < 0.55 ? color * (0.6f + 0.6f * r) : color2;
      if (f < 0.12 || f > 0.88) c *= 0.5f;  // shadow between cables
      break;
    }
    case TextureType::kChecker: {
      const auto i = static_cast<int64_t>(std::floor(u / s)),
                 j = static_cast<int64_t>(std::floor(v / s));
      c = ((i + j) & 1) ? color2 : color;
      break;
    }
    case TextureType::kImage: {
      if (!image || image->width == 0) break;  // no image: flat `color`
      const TextureImage& im = *image;
      const double tile_h = s * im.height / im.width;
      // Pixel centres at integer + 0.5; bilinear with wrap-around (tiling).
      const double x = u / s * im.width - 0.5;
      const double y = (1.0 - v / tile_h) * im.height - 0.5;
      const double fx = std::floor(x), fy = std::floor(y);
      const float ax = static_cast<float>(x - fx), ay = static_cast<float>(y - fy);
      const auto wrap = [](int64_t i, int n) { return static_cast<int>(((i % n) + n) % n); };
      const int x0 = wrap(static_cast<int64_t>(fx), im.width);
      const int x1 = wrap(static_cast<int64_t>(fx) + 1, im.width);
      const int y0 = wrap(static_cast<int64_t>(fy), im.height);
      const int y1 = wrap(static_cast<int64_t>(fy) + 1, im.height);
      const auto at = [&](int xx, int yy) {
        return im.linear[static_cast<size_t>(yy) * im.width + xx];
      };
      c = Mix(Mix(at(x0, y0), at(x1, y0), ax), Mix(at(x0, y1), at(x1, y1), ax), ay);
      break;
    }
    case TextureType::kWood: {
      const float n = FractalNoise(u * 2.0 / s, v * 12.0 / s, seed, 4);
      const double grain = std::sin((v * 40.0 / s) + 6.0 * n);
      c = color * static_cast<float>(0.8 + 0.2 * grain);
      break;
    }
  }
  // Fine detail everywhere (dirt, grain) at ~2 cm and ~8 cm.
  if (detail > 0) {
    const float n = 0.6f * ValueNoise(u / 0.02, v / 0.02, seed + 101) +
                    0.4f * ValueNoise(u / 0.08, v / 0.08, seed + 202);
    c *= static_cast<float>(1.0 - detail + 2.0 * detail * n);
  }
  return c.cwiseMax(0.0f).cwiseMin(1.0f);
}

std::shared_ptr<const TextureImage> LoadTextureImage(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), 0, "texture image does not exist");
  const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (bgr.empty() || bgr.depth() != CV_8U)
    throw InputError(path.string(), 0, "cannot read the texture image (8-bit image expected)");
  auto im = std::make_shared<TextureImage>();
  im->width = bgr.cols;
  im->height = bgr.rows;
  im->linear.resize(static_cast<size_t>(bgr.cols) * bgr.rows);
  float lut[256];
  for (int i = 0; i < 256; ++i) lut[i] = static_cast<float>(std::pow(i / 255.0, 2.2));
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      im->linear[static_cast<size_t>(y) * bgr.cols + x] =
          Eigen::Vector3f(lut[p[2]], lut[p[1]], lut[p[0]]);
    }
  return im;
}

}  // namespace inspectmap::sim
