#include "sim/render.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#ifdef INSPECTMAP_SIM_TBB
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#endif

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "sim/random.h"
#include "sim/texture.h"
#include "util/error.h"

namespace inspectmap::sim {
namespace {

// 255 * x^(1/gamma) for x in [0, 2] by linear interpolation in a 4096-entry table
// (error < 0.01 DN above x = 0.01), and the pixel noise std sqrt(read^2 + shot^2 DN)
// interpolated in the same table (single precision: the pixel loop).
class GammaLut {
 public:
  GammaLut(double gamma, double read_noise_dn, double shot_noise) : entries_(kSize + 2) {
    std::vector<double> dn(kSize + 2), sigma(kSize + 2);
    for (int i = 0; i <= kSize + 1; ++i) {
      dn[i] = 255.0 * std::pow(2.0 * i / kSize, 1.0 / gamma);
      sigma[i] = std::sqrt(read_noise_dn * read_noise_dn + shot_noise * shot_noise * dn[i]);
    }
    for (int i = 0; i <= kSize; ++i)
      entries_[i] = {static_cast<float>(dn[i]), static_cast<float>(dn[i + 1] - dn[i]),
                     static_cast<float>(sigma[i]), static_cast<float>(sigma[i + 1] - sigma[i])};
    entries_[kSize + 1] = entries_[kSize];
  }
  struct Entry {
    float dn, ddn, sigma, dsigma;  // value and step to the next entry
  };
  // DN of linear value x, and its noise std, from the table `entries` (data()).
  static float Map(const Entry* entries, float x, float* sigma) {
    const float s = std::clamp(x, 0.0f, 2.0f) * (kSize / 2.0f);
    const int i = std::min(static_cast<int>(s), kSize);
    const float f = s - static_cast<float>(i);
    const Entry& e = entries[i];
    *sigma = e.sigma + f * e.dsigma;
    return e.dn + f * e.ddn;
  }
  float Map(float x, float* sigma) const { return Map(entries_.data(), x, sigma); }
  const Entry* data() const { return entries_.data(); }

  static constexpr int kSize = 4096;

 private:
  std::vector<Entry> entries_;
};

// Per-thread working memory of a tile (reused: no construction per tile). Only ever
// used inside one tile's body, which starts no other work.
struct TileScratch {
  static constexpr int kRun = CameraRays::kTile * 8 + 4;  // a tile row of sub-samples
  NoiseCache cache;  // (only speeds up texture evaluation)
  Hit hits[kRun];
  bool ok[kRun];
  Eigen::Vector3f shaded[kRun];
  Eigen::Vector3f linear[CameraRays::kTile * CameraRays::kTile];
};
TileScratch& Scratch() {
  static thread_local TileScratch scratch;
  return scratch;
}

// The table of (gamma, read noise, shot noise), built once per distinct triple.
std::shared_ptr<const GammaLut> GetGammaLut(double gamma, double read_noise_dn, double shot_noise) {
  static std::mutex mutex;
  static std::map<std::tuple<double, double, double>, std::shared_ptr<const GammaLut>> luts;
  const std::lock_guard<std::mutex> lock(mutex);
  std::shared_ptr<const GammaLut>& lut = luts[{gamma, read_noise_dn, shot_noise}];
  if (!lut) lut = std::make_shared<const GammaLut>(gamma, read_noise_dn, shot_noise);
  return lut;
}

}  // namespace

void RenderOptions::Visit(OptionVisitor& v) {
  v.Field("pattern", &pattern,
          "anti-aliasing: quincunx (centre + shared corners) | corners (shared corners) | grid");
  v.Field("supersampling", &supersampling, "grid: sub-samples per pixel per axis (1 = none)");
  v.Field("brightness", &brightness, "global gain on the albedo");
  v.Field("gamma", &gamma, "encoding gamma");
  v.Field("read_noise_dn", &read_noise_dn, "read noise std [DN]");
  v.Field("shot_noise", &shot_noise, "shot noise std = shot_noise * sqrt(DN) [DN]");
  v.Field("vignetting", &vignetting, "relative darkening at the corners");
  v.Field("exposure_amplitude", &exposure_amplitude, "relative auto-exposure swing");
  v.Field("exposure_period_s", &exposure_period_s, "period of the exposure swing [s]");
  v.Field("max_range_m", &max_range_m, "ray length [m]");
}

void RenderOptions::Check() const {
  CheckOption(pattern == "quincunx" || pattern == "corners" || pattern == "grid", "render.pattern",
              "must be quincunx, corners or grid");
  CheckOption(supersampling >= 1 && supersampling <= 8, "render.supersampling", "must be in 1..8");
  CheckOption(brightness > 0 && gamma > 0, "render.brightness", "and gamma must be > 0");
  CheckOption(read_noise_dn >= 0 && shot_noise >= 0, "render.read_noise_dn",
              "and shot_noise must be >= 0");
  CheckOption(vignetting >= 0 && vignetting < 1, "render.vignetting", "must be in [0, 1)");
  CheckOption(exposure_amplitude >= 0 && exposure_amplitude < 1, "render.exposure_amplitude",
              "must be in [0, 1)");
  CheckOption(exposure_period_s > 0 && max_range_m > 0, "render.exposure_period_s",
              "and max_range_m must be > 0");
}

double RenderOptions::GainAt(double t_s) const {
  const double w = 2 * M_PI * t_s / exposure_period_s;
  return 1.0 + exposure_amplitude * (0.7 * std::sin(w) + 0.3 * std::sin(2.7 * w + 1.3));
}

namespace {

// The cone of a tile: planes through the camera centre along the four edges of the
// tile's outer pixel-corner rectangle, each opened just enough that every ray of the
// tile is inside (distortion bends the edges), plus a margin.
void MakeTiles(const CameraModel& camera, CameraRays* r) {
  const int T = CameraRays::kTile, ss = r->supersampling, sw = r->width * ss;
  r->tiles_x = (r->width + T - 1) / T;
  r->tiles_y = (r->height + T - 1) / T;
  r->tiles.assign(static_cast<size_t>(r->tiles_x) * r->tiles_y, CameraRays::Tile());
  std::vector<Eigen::Vector3d> dirs;
  for (int ty = 0; ty < r->tiles_y; ++ty)
    for (int tx = 0; tx < r->tiles_x; ++tx) {
      CameraRays::Tile& t = r->tiles[static_cast<size_t>(ty) * r->tiles_x + tx];
      t.x0 = tx * T;
      t.y0 = ty * T;
      t.x1 = std::min(r->width, t.x0 + T);
      t.y1 = std::min(r->height, t.y0 + T);
      dirs.clear();
      for (int y = t.y0; y < t.y1; ++y)
        for (int x = t.x0; x < t.x1; ++x)
          dirs.push_back(r->centre[static_cast<size_t>(y) * r->width + x].cast<double>());
      if (!r->corner.empty())
        for (int y = t.y0; y <= t.y1; ++y)
          for (int x = t.x0; x <= t.x1; ++x)
            dirs.push_back(r->corner[static_cast<size_t>(y) * (r->width + 1) + x].cast<double>());
      for (int y = t.y0 * ss; y < t.y1 * ss && ss > 1; ++y)
        for (int x = t.x0 * ss; x < t.x1 * ss; ++x)
          dirs.push_back(r->sub[static_cast<size_t>(y) * sw + x].cast<double>());
      Eigen::Vector3d axis = Eigen::Vector3d::Zero();
      for (const Eigen::Vector3d& d : dirs) axis += d;
      axis.normalize();
      const Eigen::Vector3d edge[4] = {
          camera.Unproject(Eigen::Vector2d(t.x0 - 0.5, t.y0 - 0.5)).normalized(),
          camera.Unproject(Eigen::Vector2d(t.x1 - 0.5, t.y0 - 0.5)).normalized(),
          camera.Unproject(Eigen::Vector2d(t.x1 - 0.5, t.y1 - 0.5)).normalized(),
          camera.Unproject(Eigen::Vector2d(t.x0 - 0.5, t.y1 - 0.5)).normalized()};
      bool ok = axis.allFinite();
      for (const Eigen::Vector3d& d : dirs) ok = ok && d.allFinite() && axis.dot(d) > 0.2;
      for (int k = 0; k < 4 && ok; ++k) {
        Eigen::Vector3d n = edge[k].cross(edge[(k + 1) % 4]);
        if (!n.allFinite() || n.norm() < 1e-9) {
          ok = false;
          break;
        }
        n.normalize();
        if (n.dot(axis) < 0) n = -n;
        // (n + l axis) . d / (axis . d) = n . d / (axis . d) + l: open the plane until
        // every ray is inside by a margin.
        double worst = 1e300;
        for (const Eigen::Vector3d& d : dirs) worst = std::min(worst, n.dot(d) / axis.dot(d));
        if (worst < 1e-6) n = (n + (2e-6 - worst) * axis).normalized();
        t.plane[k] = n;
      }
      t.cone = ok;
    }
}

}  // namespace

CameraRays MakeCameraRays(const CameraModel& camera, const RenderOptions& options) {
  CameraRays r;
  r.width = camera.width();
  r.height = camera.height();
  const bool shared_corners = options.pattern == "quincunx" || options.pattern == "corners";
  r.supersampling = shared_corners ? 1 : options.supersampling;
  const int ss = r.supersampling, sw = r.width * ss, sh = ss > 1 ? r.height * ss : 0;
  r.sub.resize(static_cast<size_t>(sw) * sh);
  if (shared_corners) {
    r.corner.resize(static_cast<size_t>(r.width + 1) * (r.height + 1));
    for (int y = 0; y <= r.height; ++y)
      for (int x = 0; x <= r.width; ++x)
        r.corner[static_cast<size_t>(y) * (r.width + 1) + x] =
            camera.Unproject(Eigen::Vector2d(x - 0.5, y - 0.5)).normalized().cast<float>();
  }
  for (int y = 0; y < sh; ++y)
    for (int x = 0; x < sw; ++x) {
      const Eigen::Vector2d uv((x + 0.5) / ss - 0.5, (y + 0.5) / ss - 0.5);
      r.sub[static_cast<size_t>(y) * sw + x] = camera.Unproject(uv).normalized().cast<float>();
    }
  r.centre.resize(static_cast<size_t>(r.width) * r.height);
  r.vignette.resize(r.centre.size());
  const double half_diag = 0.5 * std::hypot(r.width, r.height);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const size_t i = static_cast<size_t>(y) * r.width + x;
      r.centre[i] = camera.Unproject(Eigen::Vector2d(x, y)).normalized().cast<float>();
      const double rho = std::hypot(x - camera.cx(), y - camera.cy()) / half_diag;
      r.vignette[i] = static_cast<float>(1.0 - options.vignetting * std::min(1.0, rho * rho));
    }
  MakeTiles(camera, &r);
  return r;
}

void Frame::GrayImage(uint8_t* out) const {
  const uint8_t* p = rgb.data();
  const size_t n = static_cast<size_t>(width) * height;
  for (size_t i = 0; i < n; ++i) out[i] = GrayOf(p + 3 * i);
}

void RenderFrame(const World& world, const CameraRays& rays, const SE3& world_from_camera,
                 double gain, const RenderOptions& o, bool noise, uint64_t noise_key,
                 bool want_depth, Frame* out) {
  RenderFrame(world, rays, std::vector<SE3>{world_from_camera}, gain, o, noise, noise_key,
              want_depth, out);
}

void RenderFrame(const World& world, const CameraRays& rays,
                 const std::vector<SE3>& world_from_camera_samples, double gain,
                 const RenderOptions& o, bool noise, uint64_t noise_key, bool want_depth,
                 Frame* out) {
  if (world_from_camera_samples.empty()) throw UsageError("RenderFrame: no camera pose");
  const int W = rays.width, H = rays.height;
  out->width = W;
  out->height = H;
  // (Every pixel is written below: no clearing.)
  out->rgb.resize(3 * static_cast<size_t>(W) * H);
  if (want_depth)
    out->depth_m.resize(static_cast<size_t>(W) * H);
  else
    out->depth_m.clear();
  const int n_poses = static_cast<int>(world_from_camera_samples.size());
  const int depth_pose = n_poses / 2;
  std::vector<Eigen::Matrix3d> Rs;
  std::vector<Eigen::Vector3d> origins;
  for (const SE3& p : world_from_camera_samples) {
    Rs.push_back(p.rotation().matrix());
    origins.push_back(p.translation());
  }
  const Eigen::Vector3f background(0.35f, 0.38f, 0.42f);
  const int ss = rays.supersampling, sw = W * ss;
  const float inv_n = 1.0f / static_cast<float>(ss * ss);
  const std::shared_ptr<const GammaLut> lut = GetGammaLut(o.gamma, o.read_noise_dn, o.shot_noise);
  const GammaLut& gamma_lut = *lut;
  const bool quincunx = o.pattern == "quincunx";
  const bool corners_only = o.pattern == "corners";
  const bool shared_corners = quincunx || corners_only;  // the corner pass runs
  if (shared_corners && rays.corner.size() != static_cast<size_t>(W + 1) * (H + 1))
    throw UsageError("RenderFrame: render.pattern " + o.pattern +
                     " needs camera rays made with a corner pattern (MakeCameraRays)");

  // Per tile and pose: the primitives inside the tile's cone, nearest first (a tile
  // whose list is long, or that has no cone, walks the BVH instead).
  constexpr size_t kMaxCandidates = 48;
  const int n_tiles = static_cast<int>(rays.tiles.size());
  std::vector<std::vector<World::Candidate>> lists(n_tiles);
  std::vector<char> use_list(n_tiles, 0);
  std::vector<OriginRays> casters;
  for (const Eigen::Vector3d& origin : origins) casters.emplace_back(world, origin);
  // Traces the n rays cam[0..n) (camera frame) of one tile: packets of four through
  // the tile's candidates, or one by one through the BVH. `exact`: hit distances in
  // double precision (depth; the colour is the same either way). hits and
  // ok must hold n rounded up to a multiple of 4.
  auto trace_run = [&](int pose, int tile, const Eigen::Vector3f* cam, int n, bool exact,
                       Hit* hits, bool* ok) {
    const Eigen::Matrix3d& R = Rs[pose];
    const std::vector<World::Candidate>& list = lists[tile];
    for (int k = 0; k < n; k += 4) {
      const int m = std::min(4, n - k);
      Eigen::Vector3d dirs[4];
      for (int j = 0; j < 4; ++j) dirs[j] = R * cam[k + std::min(j, m - 1)].cast<double>();
      if (use_list[tile]) {
        // (hits and ok have room for a whole last packet.)
        casters[pose].Intersect4(dirs, 1e-4, o.max_range_m, list.data(),
                                 static_cast<int>(list.size()), exact, hits + k, ok + k);
      } else {
        for (int j = 0; j < m; ++j)
          ok[k + j] = world.Intersect(origins[pose], dirs[j], 1e-4, o.max_range_m, &hits[k + j]);
      }
    }
  };
  // Shades n traced rays into out[0..n) (the background where nothing was hit).
  auto shade_run = [&](const Hit* hits, const bool* ok, int n, Eigen::Vector3f* out,
                       NoiseCache* cache) {
    for (int k = 0; k < n; ++k) {
      if (ok[k]) {
        const Rgb c = world.ShadeRgb(hits[k], cache);
        out[k] = Eigen::Vector3f(c.r, c.g, c.b);
      } else {
        out[k] = background;
      }
    }
  };
  auto for_tiles = [&](const auto& body) {
#ifdef INSPECTMAP_SIM_TBB
    tbb::parallel_for(tbb::blocked_range<int>(0, n_tiles, 2),
                      [&](const tbb::blocked_range<int>& r) {
                        for (int t = r.begin(); t < r.end(); ++t) body(t);
                      });
#else
    for (int t = 0; t < n_tiles; ++t) body(t);
#endif
  };
  // Pixel noise: one hash of (key, pixel); 12 of its bits per channel.
  const uint64_t noise_base = Mix64(noise_key ^ 0x6E6F697365ull);  // "noise"
  const NormalQuantiles& normals = Quantiles();
  const float gain_f = static_cast<float>(gain * o.brightness);
  // (Everything it reads is copied to locals: the byte stores to the image may alias
  // any memory, so captured references were re-read after every store.)
  const float* const vignette = rays.vignette.data();
  const GammaLut::Entry* const gamma_entries = gamma_lut.data();
  uint8_t* const image_rgb = out->rgb.data();
  auto finish_pixel = [normals_ptr = &normals, vignette, gamma_entries, image_rgb, noise, gain_f,
                       noise_base](size_t pix, const Eigen::Vector3f& sum, float weight) {
    const float scale = gain_f * vignette[pix] * weight;
    const uint64_t h = Mix64(noise_base + 0x9E3779B97F4A7C15ull * pix);
    uint8_t* p = image_rgb + 3 * pix;
#if defined(__SSE2__)
    // The three channels side by side (lane 3 unused), the same single-precision
    // operations in the same order as the plain code below: the same bytes.
    const __m128 x = _mm_mul_ps(_mm_setr_ps(sum[0], sum[1], sum[2], 0.0f), _mm_set1_ps(scale));
    const __m128 s = _mm_mul_ps(_mm_max_ps(_mm_min_ps(x, _mm_set1_ps(2.0f)), _mm_setzero_ps()),
                                _mm_set1_ps(GammaLut::kSize / 2.0f));
    const __m128i i = _mm_cvttps_epi32(s);  // <= kSize: no clamp needed
    const __m128 f = _mm_sub_ps(s, _mm_cvtepi32_ps(i));
    alignas(16) int32_t idx[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(idx), i);
    // Rows: the entries (dn, ddn, sigma, dsigma) of the three channels; transposed to
    // columns of dn, ddn, sigma, dsigma.
    __m128 e0 = _mm_loadu_ps(&gamma_entries[idx[0]].dn), e1 = _mm_loadu_ps(&gamma_entries[idx[1]].dn),
           e2 = _mm_loadu_ps(&gamma_entries[idx[2]].dn), e3 = _mm_setzero_ps();
    _MM_TRANSPOSE4_PS(e0, e1, e2, e3);
    __m128 dn = _mm_add_ps(e0, _mm_mul_ps(f, e1));
    if (noise) {
      const __m128 sigma = _mm_add_ps(e2, _mm_mul_ps(f, e3));
      const NormalQuantiles& z = *normals_ptr;
      const __m128 n = _mm_setr_ps(z(h), z(h >> NormalQuantiles::kBits), z(h >> (2 * NormalQuantiles::kBits)), 0.0f);
      dn = _mm_add_ps(dn, _mm_mul_ps(sigma, n));
    }
    // Round half away from zero (as lround) after clamping to [0, 255].
    dn = _mm_add_ps(_mm_max_ps(_mm_min_ps(dn, _mm_set1_ps(255.0f)), _mm_setzero_ps()), _mm_set1_ps(0.5f));
    alignas(16) int32_t dn32[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(dn32), _mm_cvttps_epi32(dn));
    p[0] = static_cast<uint8_t>(dn32[0]);
    p[1] = static_cast<uint8_t>(dn32[1]);
    p[2] = static_cast<uint8_t>(dn32[2]);
#else
    uint8_t dn8[3];
    for (int c = 0; c < 3; ++c) {
      float sigma;
      float dn = GammaLut::Map(gamma_entries, sum[c] * scale, &sigma);
      if (noise) dn += sigma * (*normals_ptr)(h >> (NormalQuantiles::kBits * c));
      // Round half away from zero (as lround) after clamping to [0, 255].
      dn8[c] = static_cast<uint8_t>(std::clamp(dn, 0.0f, 255.0f) + 0.5f);
    }
    p[0] = dn8[0];
    p[1] = dn8[1];
    p[2] = dn8[2];
#endif
  };

  // Quincunx: the pixel corners, shared by four pixels, traced once per pose (each
  // tile traces the corners at its top-left; the last row/column of tiles the rest).
  const int cw = W + 1;
  // (Kept per calling thread: no allocation and page faults per frame; a nested call
  // on the same thread, e.g. from a TBB task stolen while waiting, uses its own. A
  // named reference, so the worker threads use the caller's buffer.)
  static thread_local std::vector<Eigen::Vector3f> corner_buffer;
  static thread_local bool corner_buffer_busy = false;
  std::vector<Eigen::Vector3f> own_corners;
  const bool reuse = !corner_buffer_busy;
  std::vector<Eigen::Vector3f>& corners = reuse ? corner_buffer : own_corners;
  struct Release {
    bool active;
    ~Release() {
      if (active) corner_buffer_busy = false;
    }
  } release{reuse};
  corner_buffer_busy = true;
  corners.resize(shared_corners ? static_cast<size_t>(cw) * (H + 1) : 0);
  // Motion blur: the mean of the linear (pre-gain, pre-gamma) colours over the poses,
  // summed in double (exact for equal poses: a static camera gives the unblurred image).
  std::vector<Eigen::Vector3d> total(n_poses > 1 ? static_cast<size_t>(W) * H : 0,
                                     Eigen::Vector3d::Zero());
  const double inv_poses = 1.0 / n_poses;
  for (int p = 0; p < n_poses; ++p) {
    for_tiles([&](int ti) {
      const CameraRays::Tile& tile = rays.tiles[ti];
      std::vector<World::Candidate>& list = lists[ti];
      list.clear();
      use_list[ti] = 0;
      if (tile.cone) {
        Eigen::Vector3d planes[4];
        for (int k = 0; k < 4; ++k) planes[k] = Rs[p] * tile.plane[k];
        casters[p].CollectInCone(planes, 4, &list);
        use_list[ti] = list.size() <= kMaxCandidates;
      }
      if (!shared_corners) return;
      const int cx1 = tile.x1 == W ? W + 1 : tile.x1, cy1 = tile.y1 == H ? H + 1 : tile.y1;
      TileScratch& scratch = Scratch();
      NoiseCache& cache = scratch.cache;
      Hit* hits = scratch.hits;
      bool* ok = scratch.ok;
      for (int y = tile.y0; y < cy1; ++y) {
        const size_t i0 = static_cast<size_t>(y) * cw + tile.x0;
        const int n = cx1 - tile.x0;
        trace_run(p, ti, &rays.corner[i0], n, false, hits, ok);
        shade_run(hits, ok, n, &corners[i0], &cache);
      }
    });
    const bool depth_here = want_depth && p == depth_pose;
    // Shade the pixel centres (quincunx, one ray per pixel); trace them for that or depth.
    const bool shade_centre = quincunx || (ss == 1 && !corners_only);
    const bool centre = shade_centre || depth_here;
    // The four corners of pixel (x, y), summed.
    auto corner_sum = [&](int y, int x) {
      const size_t c0 = static_cast<size_t>(y) * cw + x;
      return corners[c0] + corners[c0 + 1] + corners[c0 + cw] + corners[c0 + cw + 1];
    };
    for_tiles([&](int ti) {
      const CameraRays::Tile& tile = rays.tiles[ti];
      constexpr int T = CameraRays::kTile;
      TileScratch& scratch = Scratch();
      NoiseCache& cache = scratch.cache;
      Eigen::Vector3f* linear = scratch.linear;  // this pose's linear colours of the tile
      Hit* hits = scratch.hits;
      bool* ok = scratch.ok;
      Eigen::Vector3f* shaded = scratch.shaded;
      const int n = tile.x1 - tile.x0;
      for (int y = tile.y0; y < tile.y1; ++y) {
        Eigen::Vector3f* row = &linear[(y - tile.y0) * T];
        const size_t pix0 = static_cast<size_t>(y) * W + tile.x0;
        if (centre) {
          trace_run(p, ti, &rays.centre[pix0], n, depth_here, hits, ok);
          if (shade_centre) shade_run(hits, ok, n, shaded, &cache);
          for (int k = 0; k < n; ++k) {
            if (depth_here)
              out->depth_m[pix0 + k] =
                  ok[k] ? static_cast<float>(hits[k].t * rays.centre[pix0 + k].z()) : 0.0f;
            if (quincunx)
              row[k] = 0.5f * shaded[k] + 0.125f * corner_sum(y, tile.x0 + k);  // 1/2, 4 x 1/8
            else if (shade_centre)
              row[k] = shaded[k];
          }
        }
        if (corners_only)
          for (int k = 0; k < n; ++k) row[k] = 0.25f * corner_sum(y, tile.x0 + k);  // 4 x 1/4
        if (!shared_corners && ss > 1) {
          for (int k = 0; k < n; ++k) row[k] = Eigen::Vector3f::Zero();
          for (int j = 0; j < ss; ++j) {
            trace_run(p, ti, &rays.sub[static_cast<size_t>(y * ss + j) * sw + tile.x0 * ss],
                      n * ss, false, hits, ok);
            shade_run(hits, ok, n * ss, shaded, &cache);
            for (int k = 0; k < n * ss; ++k) row[k / ss] += shaded[k];
          }
        }
      }
      // Gain, vignetting, gamma and noise, after the last pose.
      const float weight = ss > 1 && !shared_corners ? inv_n : 1.0f;
      for (int y = tile.y0; y < tile.y1; ++y)
        for (int x = tile.x0; x < tile.x1; ++x) {
          const size_t pix = static_cast<size_t>(y) * W + x;
          const Eigen::Vector3f& sum = linear[(y - tile.y0) * T + (x - tile.x0)];
          if (n_poses == 1) {
            finish_pixel(pix, sum, weight);
          } else {
            total[pix] += sum.cast<double>();
            if (p == n_poses - 1) finish_pixel(pix, (total[pix] * inv_poses).cast<float>(), weight);
          }
        }
    });
  }
}

}  // namespace inspectmap::sim
