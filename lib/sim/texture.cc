#include "sim/texture.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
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
// Value-noise lattice values: 16 bits of the same hash (so lattice tables take two
// bytes a value), as a float in [0, 1).
inline uint16_t LatticeBits(int64_t i, int64_t j, uint64_t seed) {
  return static_cast<uint16_t>(
      Mix64(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(i) * 0xC2B2AE3D27D4EB4Full +
            static_cast<uint64_t>(j) * 0x165667B19E3779F9ull) >>
      48);
}
constexpr float kLatticeScale = 1.0f / 65536.0f;
inline float LatticeValue(int64_t i, int64_t j, uint64_t seed) {
  return static_cast<float>(LatticeBits(i, j, seed)) * kLatticeScale;
}
float Smooth(float t) { return t * t * (3.0f - 2.0f * t); }
// std::floor without the library call (equal for |x| < 2^52; surface coordinates are
// far smaller).
inline double Floor(double x) {
  if (!(std::abs(x) < 4.5e15)) return std::floor(x);
  const double f = static_cast<double>(static_cast<int64_t>(x));
  return f > x ? f - 1.0 : f;
}
// 1 inside a joint of half-width w around integer lines of x, 0 elsewhere (soft edge).
// |x - round(x)| < w, as distance to the nearest integer (round half away from zero
// gives the same distance).
float Joint(double x, double w) {
  const double f = x - Floor(x);
  const double d = std::min(f, 1.0 - f);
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

namespace {

// Cache layers (NoiseCache): each noise call site of Evaluate has its own.
enum Layer { kDetailFine = 0, kDetailCoarse = 1, kOctave0 = 2, kSpeck = 7 };

NoiseCache::Slot* SlotFor(NoiseCache* cache, int layer, uint64_t texture_seed) {
  if (!cache) return nullptr;
  const auto way = static_cast<int>((texture_seed * 0x9E3779B97F4A7C15ull) >> 61);
  return &cache->slots[std::min(layer, NoiseCache::kLayers - 1) * NoiseCache::kWays + way];
}

// Refills slot `s` with the lattice values of cell (i, j) (reusing the two shared
// with the cell it held, if that is a neighbour). Out of line: the rare path.
[[gnu::noinline]] void Refill(NoiseCache::Slot* s, int64_t i, int64_t j, uint64_t seed) {
  float* v = s->value;
  if (s->seed == seed && s->j == j && s->i + 1 == i) {  // the next cell along x
    v[0] = v[1], v[2] = v[3];
    v[1] = LatticeValue(i + 1, j, seed), v[3] = LatticeValue(i + 1, j + 1, seed);
  } else if (s->seed == seed && s->j == j && s->i - 1 == i) {
    v[1] = v[0], v[3] = v[2];
    v[0] = LatticeValue(i, j, seed), v[2] = LatticeValue(i, j + 1, seed);
  } else if (s->seed == seed && s->i == i && s->j + 1 == j) {  // along y
    v[0] = v[2], v[1] = v[3];
    v[2] = LatticeValue(i, j + 1, seed), v[3] = LatticeValue(i + 1, j + 1, seed);
  } else if (s->seed == seed && s->i == i && s->j - 1 == j) {
    v[2] = v[0], v[3] = v[1];
    v[0] = LatticeValue(i, j, seed), v[1] = LatticeValue(i + 1, j, seed);
  } else {
    v[0] = LatticeValue(i, j, seed), v[1] = LatticeValue(i + 1, j, seed);
    v[2] = LatticeValue(i, j + 1, seed), v[3] = LatticeValue(i + 1, j + 1, seed);
  }
  s->seed = seed;
  s->i = i;
  s->j = j;
}

// Value noise, reading the lattice values from `table` (if it holds the cell), else
// from `s` (the last cell of this layer, if not null), else hashing them.
inline float CachedValueNoise(double x, double y, uint64_t seed, NoiseCache::Slot* s,
                              const LatticeTable* table = nullptr) {
  if (table && table->seed == seed) [[likely]] {
    // Inside the table (the common case): the cell relative to the table's first one,
    // where truncation is floor (non-negative), one unsigned bounds check per axis.
    const double xs = x - static_cast<double>(table->i0), ys = y - static_cast<double>(table->j0);
    if (xs >= 0 && ys >= 0 && xs < static_cast<double>(table->w - 1) &&
        ys < static_cast<double>(table->h - 1)) [[likely]] {
      const auto di = static_cast<int32_t>(xs), dj = static_cast<int32_t>(ys);
      const float tx = Smooth(static_cast<float>(xs - di)), ty = Smooth(static_cast<float>(ys - dj));
      const uint16_t* p = table->value.data() + (static_cast<size_t>(dj) * table->w + di);
      const float a = p[0], b = p[1], c = p[table->w], d = p[table->w + 1];
      return ((a + (b - a) * tx) * (1 - ty) + (c + (d - c) * tx) * ty) * kLatticeScale;
    }
  }
  int64_t i, j;
  double fx, fy;
  if (std::abs(x) < 4.5e15 && std::abs(y) < 4.5e15) [[likely]] {
    // floor(): truncate, then step down for negative non-integers.
    i = static_cast<int64_t>(x);
    j = static_cast<int64_t>(y);
    fx = static_cast<double>(i);
    fy = static_cast<double>(j);
    if (fx > x) --i, fx -= 1.0;
    if (fy > y) --j, fy -= 1.0;
  } else {
    fx = std::floor(x);
    fy = std::floor(y);
    i = static_cast<int64_t>(fx);
    j = static_cast<int64_t>(fy);
  }
  // Outside the table (or without one): the hashed values, from the cache if given.
  const float tx = Smooth(static_cast<float>(x - fx)), ty = Smooth(static_cast<float>(y - fy));
  float a, b, c, d;
  if (!s) {
    a = LatticeValue(i, j, seed), b = LatticeValue(i + 1, j, seed);
    c = LatticeValue(i, j + 1, seed), d = LatticeValue(i + 1, j + 1, seed);
  } else {
    if (s->seed != seed || s->i != i || s->j != j) [[unlikely]]
      Refill(s, i, j, seed);
    a = s->value[0], b = s->value[1], c = s->value[2], d = s->value[3];
  }
  return (a + (b - a) * tx) * (1 - ty) + (c + (d - c) * tx) * ty;
}

const LatticeTable* TableFor(const LatticeTables* tables, int layer) {
  return tables && layer < LatticeTables::kLayers ? &tables->layer[layer] : nullptr;
}

// Fractal sum of octaves; octave o uses layer kOctave0 + o.
float CachedFractalNoise(double x, double y, uint64_t seed, int octaves, NoiseCache* cache,
                         const LatticeTables* tables = nullptr) {
  float sum = 0, amp = 0.5f, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * CachedValueNoise(x, y, seed + 7919 * o, SlotFor(cache, kOctave0 + o, seed),
                                  TableFor(tables, kOctave0 + o));
    norm += amp;
    amp *= 0.5f;
    x *= 2.03;
    y *= 2.03;
  }
  return sum / norm;
}

}  // namespace

float ValueNoise(double x, double y, uint64_t seed, NoiseCache* cache) {
  return CachedValueNoise(x, y, seed, SlotFor(cache, kSpeck, seed));
}

float FractalNoise(double x, double y, uint64_t seed, int octaves, NoiseCache* cache) {
  return CachedFractalNoise(x, y, seed, octaves, cache);
}

namespace {

// The colour of a texture before the fine detail.
// `noise` (if not null): the base noise, already evaluated (LatticeTables::Batch; not
// for posters, whose picture noise is read only where needed).
[[gnu::always_inline]] inline Eigen::Vector3f BaseColour(const Texture& tex, double u, double v,
                                                         NoiseCache* cache, const float* noise) {
  const LatticeTables* tab = tex.tables.get();
  const double s = tex.scale;
  const double inv_s = tab ? tab->inv_scale : 1.0 / s;  // (multiplications below, not divisions)
  const Eigen::Vector3f& color = tex.color;
  const Eigen::Vector3f& color2 = tex.color2;
  const uint64_t seed = tex.seed;
  Eigen::Vector3f c = color;
  switch (tex.type) {
    case TextureType::kNoise: {
      const double k = 2.0 * inv_s;
      const float n = noise ? *noise : CachedFractalNoise(u * k, v * k, seed, 5, cache, tab);
      c = Mix(color2, color, std::clamp((n - 0.2f) * 1.6f, 0.0f, 1.0f));
      break;
    }
    case TextureType::kBricks: {
      const double bv = v * (inv_s * (1 / 0.075));  // rows of 0.075 s, bricks 0.24 s long
      const double row = Floor(bv);
      const double uu = u * (inv_s * (1 / 0.24)) + (static_cast<int64_t>(row) % 2 ? 0.5 : 0.0);
      const float shade = 0.75f + 0.5f * CellRandom(static_cast<int64_t>(Floor(uu)),
                                                    static_cast<int64_t>(row), seed);
      c = color * shade;
      if (Joint(bv, 0.08) > 0 || Joint(uu, 0.03) > 0) c = color2;
      break;
    }
    case TextureType::kPanels: {
      const double pw = 1.2 * s, ph = 0.6 * s;
      const double pu = u * (inv_s * (1 / 1.2)), pv = v * (inv_s * (1 / 0.6));
      const float shade = 0.85f + 0.3f * CellRandom(static_cast<int64_t>(Floor(pu)),
                                                    static_cast<int64_t>(Floor(pv)), seed);
      c = color * shade;
      const double fu = pu - Floor(pu), fv = pv - Floor(pv);
      // Screws near the four corners.
      const double su = std::min(fu, 1 - fu) * pw, sv = std::min(fv, 1 - fv) * ph;
      const double du = su - 0.04 * s, dv = sv - 0.04 * s;
      if (du * du + dv * dv < 0.012 * s * 0.012 * s) c = color2;
      if (Joint(pu, 0.006 * inv_s) > 0 || Joint(pv, 0.012 * inv_s) > 0) c = color2 * 0.6f;
      break;
    }
    case TextureType::kTiles: {
      const double tu = u * (inv_s * (1 / 0.4)), tv = v * (inv_s * (1 / 0.4));  // 0.4 s tiles
      const float shade = 0.8f + 0.4f * CellRandom(static_cast<int64_t>(Floor(tu)),
                                                   static_cast<int64_t>(Floor(tv)), seed);
      const float speck =
          noise ? *noise
                : CachedValueNoise(u * (inv_s * (1 / 0.015)), v * (inv_s * (1 / 0.015)), seed + 3,
                                   SlotFor(cache, kSpeck, seed), TableFor(tab, kSpeck));
      c = color * (shade * (0.85f + 0.3f * speck));
      if (Joint(tu, 0.015) > 0 || Joint(tv, 0.015) > 0) c = color2;
      break;
    }
    case TextureType::kPoster: {
      const double w = tex.size.x(), h = tex.size.y();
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
        const auto line = static_cast<int64_t>(Floor(lv));
        if (lv - Floor(lv) < 0.6) {
          const double wu = (bu - 0.08) * 14.0;
          const auto word = static_cast<int64_t>(Floor(wu));
          const float len = 0.45f + 0.5f * CellRandom(word, line, seed + 11);
          const bool line_end = bu > 0.5 + 0.42 * CellRandom(line, 99, seed);
          if (wu - Floor(wu) < len && !line_end) c = color2;
        }
        // A picture block on some posters.
        if (CellRandom(5, 5, seed) > 0.5 && InRect(bu, bv, 0.55, 0.35, 0.9, 0.7)) {
          const float n = CachedFractalNoise(u * 20.0, v * 20.0, seed + 5, 3, cache, tab);
          c = Mix(color2, Eigen::Vector3f(0.8f, 0.5f, 0.2f), n);
        }
      }
      break;
    }
    case TextureType::kDoor: {
      const double w = tex.size.x(), h = tex.size.y();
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
      const double b = v * (inv_s * (1 / 0.05));  // bands of 0.05 s
      const auto k = static_cast<int64_t>(Floor(b));
      const float r = CellRandom(k, 0, seed);
      const double f = b - Floor(b);
      c = r < 0.55 ? color * (0.6f + 0.6f * r) : color2;
      if (f < 0.12 || f > 0.88) c *= 0.5f;  // shadow between cables
      break;
    }
    case TextureType::kChecker: {
      const auto i = static_cast<int64_t>(Floor(u * inv_s)),
                 j = static_cast<int64_t>(Floor(v * inv_s));
      c = ((i + j) & 1) ? color2 : color;
      break;
    }
    case TextureType::kImage: {
      if (!tex.image || tex.image->width == 0) break;  // no image: flat `color`
      const TextureImage& im = *tex.image;
      const double tile_h = s * im.height / im.width;
      // Pixel centres at integer + 0.5; bilinear with wrap-around (tiling).
      const double x = u / s * im.width - 0.5;
      const double y = (1.0 - v / tile_h) * im.height - 0.5;
      const double fx = Floor(x), fy = Floor(y);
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
      const float n =
          noise ? *noise : CachedFractalNoise(u * 2.0 * inv_s, v * 12.0 * inv_s, seed, 4, cache, tab);
      const double grain = std::sin((v * 40.0 * inv_s) + 6.0 * n);
      c = color * static_cast<float>(0.8 + 0.2 * grain);
      break;
    }
  }
  return c;
}

// The fine detail (dirt, grain) at ~2 cm and ~8 cm (lattice 1/50, 1/12.5 m), of value
// n = 0.6 fine + 0.4 coarse, and the final clamp.
[[gnu::always_inline]] inline Eigen::Vector3f WithDetail(const Texture& t, Eigen::Vector3f c,
                                                         float n) {
  if (t.detail > 0) c *= static_cast<float>(1.0 - t.detail + 2.0 * t.detail * n);
  return c.cwiseMax(0.0f).cwiseMin(1.0f);
}

}  // namespace

namespace {

// The batch's base noise and detail noise at (u, v); false if a lane is outside its
// table. Four lanes at a time in SSE2 (every x86-64 CPU has it), else in plain code.
[[gnu::always_inline]] inline bool BatchNoise(const LatticeTables::Batch& b, double u, double v,
                                              float* base, float* fine) {
  const auto uf = static_cast<float>(u), vf = static_cast<float>(v);
#if defined(__SSE2__)
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), three = _mm_set1_ps(3.0f),
               two = _mm_set1_ps(2.0f), mask16 = _mm_castsi128_ps(_mm_set1_epi32(0xFFFF));
  __m128 sa = zero, sb = zero;
  for (int l0 = 0; l0 < b.lanes; l0 += 4) {
    const __m128 xs = _mm_sub_ps(_mm_mul_ps(_mm_set1_ps(uf), _mm_loadu_ps(b.fx + l0)),
                                 _mm_loadu_ps(b.ox + l0));
    const __m128 ys = _mm_sub_ps(_mm_mul_ps(_mm_set1_ps(vf), _mm_loadu_ps(b.fy + l0)),
                                 _mm_loadu_ps(b.oy + l0));
    const __m128 inside =
        _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(xs, zero), _mm_cmpge_ps(ys, zero)),
                   _mm_and_ps(_mm_cmplt_ps(xs, _mm_loadu_ps(b.xmax + l0)),
                              _mm_cmplt_ps(ys, _mm_loadu_ps(b.ymax + l0))));
    if (_mm_movemask_ps(inside) != 0xF) return false;
    const __m128i ix = _mm_cvttps_epi32(xs), iy = _mm_cvttps_epi32(ys);  // floor (>= 0)
    const __m128 fx = _mm_sub_ps(xs, _mm_cvtepi32_ps(ix)), fy = _mm_sub_ps(ys, _mm_cvtepi32_ps(iy));
    const __m128 tx = _mm_mul_ps(_mm_mul_ps(fx, fx), _mm_sub_ps(three, _mm_mul_ps(two, fx)));
    const __m128 ty = _mm_mul_ps(_mm_mul_ps(fy, fy), _mm_sub_ps(three, _mm_mul_ps(two, fy)));
    // Cell index iy * w + ix, exact in float (tables have < 2^24 entries).
    const __m128 w = _mm_cvtepi32_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(b.w + l0)));
    alignas(16) int32_t index[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(index),
                    _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(_mm_cvtepi32_ps(iy), w), _mm_cvtepi32_ps(ix))));
    // Two 32-bit reads per lane: (a, b) of row iy, (c, d) of row iy + 1.
    alignas(16) uint32_t top[4], bottom[4];
    for (int k = 0; k < 4; ++k) {
      const uint16_t* p = b.data[l0 + k] + index[k];
      std::memcpy(&top[k], p, 4);
      std::memcpy(&bottom[k], p + b.w[l0 + k], 4);
    }
    const __m128i t = _mm_load_si128(reinterpret_cast<const __m128i*>(top));
    const __m128i d = _mm_load_si128(reinterpret_cast<const __m128i*>(bottom));
    const __m128 va = _mm_cvtepi32_ps(_mm_and_si128(t, _mm_castps_si128(mask16)));
    const __m128 vb = _mm_cvtepi32_ps(_mm_srli_epi32(t, 16));
    const __m128 vc = _mm_cvtepi32_ps(_mm_and_si128(d, _mm_castps_si128(mask16)));
    const __m128 vd = _mm_cvtepi32_ps(_mm_srli_epi32(d, 16));
    const __m128 top_row = _mm_add_ps(va, _mm_mul_ps(_mm_sub_ps(vb, va), tx));
    const __m128 bottom_row = _mm_add_ps(vc, _mm_mul_ps(_mm_sub_ps(vd, vc), tx));
    const __m128 n = _mm_add_ps(_mm_mul_ps(top_row, _mm_sub_ps(one, ty)), _mm_mul_ps(bottom_row, ty));
    sa = _mm_add_ps(sa, _mm_mul_ps(n, _mm_loadu_ps(b.wa + l0)));
    sb = _mm_add_ps(sb, _mm_mul_ps(n, _mm_loadu_ps(b.wb + l0)));
  }
  alignas(16) float ra[4], rb[4];
  _mm_store_ps(ra, sa);
  _mm_store_ps(rb, sb);
  *base = ((ra[0] + ra[1]) + (ra[2] + ra[3])) * kLatticeScale;
  *fine = ((rb[0] + rb[1]) + (rb[2] + rb[3])) * kLatticeScale;
  return true;
#else
  float sa = 0, sb = 0;
  for (int l = 0; l < b.lanes; ++l) {
    const float xs = uf * b.fx[l] - b.ox[l], ys = vf * b.fy[l] - b.oy[l];
    if (!(xs >= 0 && ys >= 0 && xs < b.xmax[l] && ys < b.ymax[l])) return false;
    const auto ix = static_cast<int32_t>(xs), iy = static_cast<int32_t>(ys);
    const float tx = Smooth(xs - static_cast<float>(ix)), ty = Smooth(ys - static_cast<float>(iy));
    const uint16_t* p = b.data[l] + (static_cast<size_t>(iy) * b.w[l] + ix);
    const float a = p[0], bb = p[1], c = p[b.w[l]], d = p[b.w[l] + 1];
    const float n = (a + (bb - a) * tx) * (1 - ty) + (c + (d - c) * tx) * ty;
    sa += b.wa[l] * n;
    sb += b.wb[l] * n;
  }
  *base = sa * kLatticeScale;
  *fine = sb * kLatticeScale;
  return true;
#endif
}

}  // namespace

namespace {
Rgb ToRgb(const Eigen::Vector3f& c) { return {c[0], c[1], c[2]}; }
}  // namespace

Rgb Texture::Albedo(double u, double v, NoiseCache* cache) const {
  const LatticeTables* tab = tables.get();
  if (tab && tab->batch.lanes > 0) [[likely]] {
    float base, fine;
    if (BatchNoise(tab->batch, u, v, &base, &fine)) [[likely]]
      return ToRgb(WithDetail(*this, BaseColour(*this, u, v, cache, &base), fine));
  }
  const Eigen::Vector3f c = BaseColour(*this, u, v, cache, nullptr);
  if (!(detail > 0)) return ToRgb(WithDetail(*this, c, 0));
  const float n = 0.6f * CachedValueNoise(u * 50.0, v * 50.0, seed + 101,
                                           SlotFor(cache, kDetailFine, seed),
                                           TableFor(tab, kDetailFine)) +
                  0.4f * CachedValueNoise(u * 12.5, v * 12.5, seed + 202,
                                           SlotFor(cache, kDetailCoarse, seed),
                                           TableFor(tab, kDetailCoarse));
  return ToRgb(WithDetail(*this, c, n));
}

size_t LatticeTables::entries() const {
  size_t n = 0;
  for (const LatticeTable& t : layer) n += t.value.size();
  return n;
}

void Texture::BuildTables(double u0, double u1, double v0, double v1, size_t max_entries) {
  // The value-noise layers Evaluate reads for this type: (layer, seed, x and y per
  // metre of u and v) for octave 0, and the number of octaves (x2.03 each).
  struct Spec {
    int layer;
    uint64_t seed;
    double fx, fy;
    int octaves;
    bool detail = false;  // a detail layer (else base noise)
    float weight = 1;     // detail: its weight (base: the fractal's amp / norm)
  };
  std::vector<Spec> specs;
  const double s = scale;
  if (type == TextureType::kNoise) specs.push_back({kOctave0, seed, 2.0 / s, 2.0 / s, 5});
  if (type == TextureType::kTiles) specs.push_back({kSpeck, seed + 3, 1 / (0.015 * s), 1 / (0.015 * s), 1});
  // (A poster's picture noise is read only inside the picture block: tables, no batch.)
  const bool picture = type == TextureType::kPoster && CellRandom(5, 5, seed) > 0.5;
  if (picture) specs.push_back({kOctave0, seed + 5, 20.0, 20.0, 3});
  if (type == TextureType::kWood) specs.push_back({kOctave0, seed, 2.0 / s, 12.0 / s, 4});
  if (detail > 0) {
    specs.push_back({kDetailFine, seed + 101, 50.0, 50.0, 1, true, 0.6f});
    specs.push_back({kDetailCoarse, seed + 202, 12.5, 12.5, 1, true, 0.4f});
  }
  auto built = std::make_shared<LatticeTables>();
  LatticeTables::Batch& batch = built->batch;
  int lanes = 0;
  bool batchable = true;  // every layer has a table
  for (const Spec& spec : specs) {
    float norm = 0;
    for (int o = 0; o < spec.octaves; ++o) norm += std::ldexp(0.5f, -o);
    for (int o = 0; o < spec.octaves; ++o) {
      const int layer = spec.layer + o;
      if (layer >= LatticeTables::kLayers) {
        batchable = false;
        break;
      }
      const double g = std::pow(2.03, o);
      const double xa = u0 * spec.fx * g, xb = u1 * spec.fx * g;
      const double ya = v0 * spec.fy * g, yb = v1 * spec.fy * g;
      if (!(std::abs(xa) < 1e12 && std::abs(xb) < 1e12 && std::abs(ya) < 1e12 && std::abs(yb) < 1e12)) {
        batchable = false;
        continue;
      }
      // Two cells of margin for rounding of the coordinates.
      const auto i0 = static_cast<int64_t>(std::floor(std::min(xa, xb))) - 2;
      const auto i1 = static_cast<int64_t>(std::floor(std::max(xa, xb))) + 3;
      const auto j0 = static_cast<int64_t>(std::floor(std::min(ya, yb))) - 2;
      const auto j1 = static_cast<int64_t>(std::floor(std::max(ya, yb))) + 3;
      const int64_t w = i1 - i0 + 1, h = j1 - j0 + 1;
      if (static_cast<double>(w) * static_cast<double>(h) > static_cast<double>(max_entries)) {
        batchable = false;
        continue;
      }
      // The batch computes cell indices in float: exact below 2^24 entries.
      if (static_cast<double>(w) * static_cast<double>(h) >= 16777216.0) batchable = false;
      LatticeTable& t = built->layer[layer];
      t.seed = spec.seed + 7919 * static_cast<uint64_t>(o);
      t.i0 = i0;
      t.j0 = j0;
      t.w = w;
      t.h = h;
      t.value.resize(static_cast<size_t>(w * h));
      for (int64_t j = 0; j < h; ++j)
        for (int64_t i = 0; i < w; ++i)
          t.value[static_cast<size_t>(j * w + i)] = LatticeBits(i0 + i, j0 + j, t.seed);
      if (picture && !spec.detail) continue;
      const int l = lanes++;
      batch.fx[l] = static_cast<float>(spec.fx * g);
      batch.fy[l] = static_cast<float>(spec.fy * g);
      batch.ox[l] = static_cast<float>(i0);
      batch.oy[l] = static_cast<float>(j0);
      batch.xmax[l] = static_cast<float>(w - 1);
      batch.ymax[l] = static_cast<float>(h - 1);
      batch.wa[l] = spec.detail ? 0.0f : std::ldexp(0.5f, -o) / norm;
      batch.wb[l] = spec.detail ? spec.weight : 0.0f;
      batch.w[l] = static_cast<int32_t>(w);
      batch.data[l] = t.value.data();
    }
  }
  // Unused lanes read a 2 x 2 table of zeros at cell (0, 0) with weight 0.
  static const uint16_t kZeros[4] = {0, 0, 0, 0};
  batch.lanes = batchable ? (lanes + 3) / 4 * 4 : 0;
  for (int l = lanes; l < LatticeTables::kLayers; ++l) {
    batch.fx[l] = batch.fy[l] = 0;
    batch.ox[l] = batch.oy[l] = -0.5f;
    batch.xmax[l] = batch.ymax[l] = 1;
    batch.wa[l] = batch.wb[l] = 0;
    batch.w[l] = 2;
    batch.data[l] = kZeros;
  }
  built->inv_scale = 1.0 / scale;
  tables = std::move(built);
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
