#include "sim/render.h"

#include <algorithm>
#include <cmath>

#ifdef INSPECTMAP_SIM_TBB
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#endif

#include "sim/random.h"
#include "sim/texture.h"
#include "util/error.h"

namespace inspectmap::sim {
namespace {

// Approximately standard normal from one hash: the sum of four 16-bit uniforms
// (Irwin-Hall, variance 4/12), scaled; no transcendental functions in the pixel loop.
inline double FastNormal(uint64_t h) {
  h = Mix64(h);
  const double s =
      static_cast<double>((h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48));
  return (s / 65536.0 - 2.0) * 1.7320508075688772;
}

// 255 * x^(1/gamma) for x in [0, 2] by linear interpolation in a 4096-entry table
// (error < 0.01 DN above x = 0.01).
class GammaLut {
 public:
  explicit GammaLut(double gamma) : table_(kSize + 2) {
    for (int i = 0; i <= kSize + 1; ++i) table_[i] = 255.0 * std::pow(2.0 * i / kSize, 1.0 / gamma);
  }
  double Map(float x) const {
    const double s = std::clamp(static_cast<double>(x), 0.0, 2.0) * (kSize / 2.0);
    const int i = std::min(static_cast<int>(s), kSize);
    return table_[i] + (s - i) * (table_[i + 1] - table_[i]);
  }

 private:
  static constexpr int kSize = 4096;
  std::vector<double> table_;
};

}  // namespace

void RenderOptions::Visit(OptionVisitor& v) {
  v.Field("pattern", &pattern, "anti-aliasing: quincunx (centre + shared corners) | grid");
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
  CheckOption(pattern == "quincunx" || pattern == "grid", "render.pattern",
              "must be quincunx or grid");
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

CameraRays MakeCameraRays(const CameraModel& camera, const RenderOptions& options) {
  CameraRays r;
  r.width = camera.width();
  r.height = camera.height();
  r.supersampling = options.pattern == "quincunx" ? 1 : options.supersampling;
  const int ss = r.supersampling, sw = r.width * ss, sh = ss > 1 ? r.height * ss : 0;
  r.sub.resize(static_cast<size_t>(sw) * sh);
  if (options.pattern == "quincunx") {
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
  return r;
}

uint8_t Frame::Gray(int x, int y) const {
  const uint8_t* p = &rgb[3 * (static_cast<size_t>(y) * width + x)];
  return static_cast<uint8_t>(std::lround(0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]));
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
  out->width = rays.width;
  out->height = rays.height;
  out->rgb.assign(3 * static_cast<size_t>(rays.width) * rays.height, 0);
  if (want_depth)
    out->depth_m.assign(static_cast<size_t>(rays.width) * rays.height, 0.0f);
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
  const int ss = rays.supersampling, sw = rays.width * ss;
  const float inv_n = 1.0f / static_cast<float>(ss * ss);
  const GammaLut gamma_lut(o.gamma);

  const bool quincunx = o.pattern == "quincunx";
  auto trace = [&](int pose, const Eigen::Vector3f& dir_cam, Hit* hit) {
    return world.Intersect(origins[pose], Rs[pose] * dir_cam.cast<double>(), 1e-4, o.max_range_m,
                           hit);
  };
  auto for_rows = [&](int rows, const auto& body) {
#ifdef INSPECTMAP_SIM_TBB
    tbb::parallel_for(tbb::blocked_range<int>(0, rows, 8), [&](const tbb::blocked_range<int>& r) {
      for (int y = r.begin(); y < r.end(); ++y) body(y);
    });
#else
    for (int y = 0; y < rows; ++y) body(y);
#endif
  };
  // Quincunx: the pixel corners, shared by four pixels, traced once (per pose).
  std::vector<std::vector<Eigen::Vector3f>> corner_sets(quincunx ? n_poses : 0);
  const int cw = rays.width + 1;
  for (int p = 0; p < static_cast<int>(corner_sets.size()); ++p) {
    std::vector<Eigen::Vector3f>& corners = corner_sets[p];
    corners.resize(static_cast<size_t>(cw) * (rays.height + 1));
    for_rows(rays.height + 1, [&](int y) {
      for (int x = 0; x < cw; ++x) {
        const size_t i = static_cast<size_t>(y) * cw + x;
        Hit hit;
        corners[i] = trace(p, rays.corner[i], &hit) ? world.Shade(hit) : background;
      }
    });
  }
  // Motion blur: the mean of the linear (pre-gain, pre-gamma) colours over the poses,
  // summed in double (exact for equal poses: a static camera gives the unblurred image).
  const double inv_poses = 1.0 / n_poses;
  for_rows(rays.height, [&](int y) {
    for (int x = 0; x < rays.width; ++x) {
      const size_t pix = static_cast<size_t>(y) * rays.width + x;
      Eigen::Vector3d total = Eigen::Vector3d::Zero();
      float weight = 1.0f;
      for (int p = 0; p < n_poses; ++p) {
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        Hit centre_hit;
        bool centre_ok = false;
        const bool depth_here = want_depth && p == depth_pose;
        if (quincunx || (depth_here && ss > 1) || ss == 1) {
          centre_ok = trace(p, rays.centre[pix], &centre_hit);
          if (depth_here && centre_ok)
            out->depth_m[pix] = static_cast<float>(centre_hit.t * rays.centre[pix].z());
        }
        if (quincunx) {
          const std::vector<Eigen::Vector3f>& corners = corner_sets[p];
          // Centre 1/2, corners 1/8 each.
          const size_t c0 = static_cast<size_t>(y) * cw + x;
          sum = 0.5f * (centre_ok ? world.Shade(centre_hit) : background) +
                0.125f * (corners[c0] + corners[c0 + 1] + corners[c0 + cw] + corners[c0 + cw + 1]);
        } else if (ss == 1) {
          sum = centre_ok ? world.Shade(centre_hit) : background;
        } else {
          for (int j = 0; j < ss; ++j)
            for (int i = 0; i < ss; ++i) {
              Hit hit;
              sum += trace(p, rays.sub[static_cast<size_t>(y * ss + j) * sw + x * ss + i], &hit)
                         ? world.Shade(hit)
                         : background;
            }
          weight = inv_n;
        }
        total += sum.cast<double>();
      }
      const float scale = static_cast<float>(gain * o.brightness) * rays.vignette[pix] * weight;
      const Eigen::Vector3f sum = (total * inv_poses).cast<float>();
      for (int c = 0; c < 3; ++c) {
        double dn = gamma_lut.Map(sum[c] * scale);
        if (noise) {
          const double sigma = std::sqrt(o.read_noise_dn * o.read_noise_dn +
                                         o.shot_noise * o.shot_noise * std::max(0.0, dn));
          dn += sigma * FastNormal(HashKeys(noise_key, pix, static_cast<uint64_t>(c)));
        }
        out->rgb[3 * pix + c] = static_cast<uint8_t>(std::clamp(std::lround(dn), 0l, 255l));
      }
    }
  });
}

}  // namespace inspectmap::sim
