// The fast paths of the renderer against the plain ones: tile cones with candidate
// lists and 4-wide packets against the full BVH walk, and texture lattice tables and
// the noise cache against hashing every lattice value.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/random.h"
#include "sim/render.h"
#include "sim/texture.h"
#include "sim/world.h"
#include "util/error.h"
#include "sim_test_util.h"

namespace inspectmap::sim {
namespace {

struct View {
  const char* world;
  Eigen::Vector3d position;
  double yaw_deg;
};
const View kViews[] = {{"corridor", {5, 0, 1.2}, 0},
                       {"corridor", {30, 0.8, 2.0}, 170},
                       {"vicon_room", {-2, -2, 1.2}, 45},
                       {"machine_hall", {0, -8, 2}, 90},
                       {"office_desk", {0, -0.6, 1.4}, 90}};

SE3 Pose(const View& v, double pitch_deg = -10) {
  const double yaw = v.yaw_deg * M_PI / 180;
  Eigen::Matrix3d r;  // camera z forward along yaw, y down
  r.col(2) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(0) = r.col(1).cross(r.col(2));
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(pitch_deg * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return SE3(SO3(r * tilt), v.position);
}

// The EuRoC cam0 model at a third of the resolution (distorted rays).
std::unique_ptr<CameraModel> SmallRadTan() {
  return MakeCameraModel(CameraModelType::kRadTan, 250, 160, 152.9, 152.4, 122.4, 82.8,
                         {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
}

// 255 (gain x vignette x linear)^(1/gamma), as RenderFrame without noise.
double Dn(const RenderOptions& o, float vignette, float linear) {
  return 255.0 * std::pow(std::clamp(static_cast<double>(linear * vignette), 0.0, 2.0),
                          1.0 / o.gamma);
}

// Every pixel's depth and colour from the tile renderer (corners, quincunx, 1 ray per
// pixel) equal a per-ray reference that walks the full BVH (World::Intersect) for the
// centre and corner rays.
TEST(Render, TilesAndPacketsMatchTheFullWalk) {
  const auto camera = SmallRadTan();
  for (const char* pattern : {"corners", "quincunx", "grid"}) {
    RenderOptions ro;
    ro.pattern = pattern;
    ro.supersampling = 1;
    const CameraRays rays = MakeCameraRays(*camera, ro);
    ASSERT_EQ(rays.tiles.size(), 16u * 10u);
    for (const View& v : kViews) {
      const World world = LoadWorld(test::WorldPath(v.world));
      const SE3 pose = Pose(v);
      Frame f;
      RenderFrame(world, rays, pose, 1.0, ro, false, 0, true, &f);
      const Eigen::Matrix3d R = pose.rotation().matrix();
      const Eigen::Vector3f background(0.35f, 0.38f, 0.42f);
      auto shade = [&](const Eigen::Vector3f& dir, Hit* hit, bool* ok) {
        *ok = world.Intersect(pose.translation(), R * dir.cast<double>(), 1e-4, ro.max_range_m,
                              hit);
        return *ok ? world.Shade(*hit) : background;
      };
      int depth_off = 0, colour_off = 0, colour_far = 0;
      double worst_depth = 0;
      const int W = rays.width;
      for (int y = 0; y < rays.height; ++y)
        for (int x = 0; x < W; ++x) {
          const size_t pix = static_cast<size_t>(y) * W + x;
          Hit hit;
          bool ok;
          Eigen::Vector3f lin = shade(rays.centre[pix], &hit, &ok);
          const double z = ok ? hit.t * rays.centre[pix].z() : 0.0;
          const double dz = std::abs(f.depth_m[pix] - z);
          worst_depth = std::max(worst_depth, dz / std::max(z, 1.0));
          depth_off += dz > 1e-5 * std::max(z, 1.0);
          if (ro.pattern != "grid") {
            Eigen::Vector3f corners = Eigen::Vector3f::Zero();
            for (int j = 0; j < 2; ++j)
              for (int i = 0; i < 2; ++i) {
                Hit h;
                bool hit_ok;
                corners += shade(rays.corner[static_cast<size_t>(y + j) * (W + 1) + x + i], &h,
                                 &hit_ok);
              }
            if (ro.pattern == "quincunx")
              lin = 0.5f * lin + 0.125f * corners;
            else
              lin = 0.25f * corners;
          }
          for (int c = 0; c < 3; ++c) {
            const double d = std::abs(f.rgb[3 * pix + c] - Dn(ro, rays.vignette[pix], lin[c]));
            colour_off += d > 0.51;
            colour_far += d > 1.51;
          }
        }
      const int n = rays.width * rays.height;
      std::printf("%-9s %-12s yaw %4.0f: depth off %d (worst %.1e rel), colour off by 1 DN %d, more %d of %d\n",
                  pattern, v.world, v.yaw_deg, depth_off, worst_depth, colour_off, colour_far, 3 * n);
      // A ray within float rounding of an edge may pick the neighbouring primitive.
      EXPECT_LE(depth_off, n / 1000) << v.world;
      EXPECT_LE(colour_off, 3 * n / 200) << v.world;
      EXPECT_LE(colour_far, 3 * n / 1000) << v.world;
    }
  }
}

// Rays made for one pattern and rendered with another that needs the pixel corners
// are refused (they would be read past the end of the ray table).
TEST(Render, CornerPatternsNeedCornerRays) {
  const auto camera = SmallRadTan();
  RenderOptions grid;
  grid.pattern = "grid";
  grid.supersampling = 1;
  const CameraRays rays = MakeCameraRays(*camera, grid);
  const World world = LoadWorld(test::WorldPath("vicon_room"));
  Frame f;
  RenderFrame(world, rays, Pose(kViews[2]), 1.0, grid, false, 0, false, &f);
  EXPECT_EQ(f.rgb.size(), 3u * 250 * 160);
  for (const char* pattern : {"corners", "quincunx"}) {
    RenderOptions o;
    o.pattern = pattern;
    EXPECT_THROW(RenderFrame(world, rays, Pose(kViews[2]), 1.0, o, false, 0, false, &f), UsageError)
        << pattern;
  }
}

// Four-wide packets give the scalar nearest hit for random rays (all primitives as
// candidates, no cone): exact double distances when asked, else single precision;
// surface coordinates at the single-precision distance.
TEST(Render, PacketIntersectionMatchesScalar) {
  for (const View& v : kViews) {
    const World world = LoadWorld(test::WorldPath(v.world));
    std::vector<World::Candidate> all;
    world.CollectInCone(v.position, nullptr, 0, &all);
    ASSERT_EQ(all.size(), world.primitives().size());
    const OriginRays rays(world, v.position);
    Rng rng(HashKeys(7, static_cast<uint64_t>(v.yaw_deg)));
    int same = 0, total = 0;
    double worst_t = 0, worst_uv = 0;
    for (int k = 0; k < 2000; ++k) {
      Eigen::Vector3d dirs[4];
      for (auto& d : dirs)
        d = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
      Hit hits[4], single[4];
      bool ok[4], ok_single[4];
      rays.Intersect4(dirs, 1e-4, 100, all.data(), static_cast<int>(all.size()), true, hits, ok);
      rays.Intersect4(dirs, 1e-4, 100, all.data(), static_cast<int>(all.size()), false, single,
                      ok_single);
      for (int i = 0; i < 4; ++i) {
        Hit ref;
        const bool ref_ok = world.Intersect(v.position, dirs[i], 1e-4, 100, &ref);
        ++total;
        ASSERT_EQ(ok[i], ref_ok);
        ASSERT_EQ(ok_single[i], ref_ok);
        if (!ok[i]) continue;
        EXPECT_EQ(single[i].primitive, hits[i].primitive);
        EXPECT_EQ(single[i].u, hits[i].u);  // the colour does not depend on exact_t
        // Single precision: relative ~1e-7 / |cos incidence| (grazing rays lose most).
        EXPECT_NEAR(single[i].t, hits[i].t, 1e-4 * hits[i].t);
        worst_t = std::max(worst_t, std::abs(single[i].t - hits[i].t) / hits[i].t);
        if (hits[i].primitive == ref.primitive) {
          ++same;
          EXPECT_NEAR(hits[i].t, ref.t, 1e-12 * (1 + ref.t));
          EXPECT_NEAR(hits[i].u, ref.u, 1e-4 * ref.t);
          EXPECT_NEAR(hits[i].v, ref.v, 1e-4 * ref.t);
          // (Cylinders: the normal follows the hit point, ~1e-4 m off on a 4 cm pipe.)
          EXPECT_LT((hits[i].normal - ref.normal).norm(), 5e-3);
          worst_uv = std::max(worst_uv, std::abs(hits[i].u - ref.u) + std::abs(hits[i].v - ref.v));
        } else {
          // Another primitive at (nearly) the same distance.
          EXPECT_NEAR(hits[i].t, ref.t, 1e-5 * (1 + ref.t));
        }
      }
    }
    EXPECT_GE(same, total - total / 1000) << v.world;
    std::printf("%-12s packets: %d of %d rays on the same primitive, single-precision t off by "
                "<= %.1e (relative), u + v by <= %.1e m\n",
                v.world, same, total, worst_t, worst_uv);
  }
}

// The noise cache returns the hashed values bit for bit; lattice tables (read in one
// single-precision batch of layers) within 1e-3 of them, inside and outside the
// tables' range.
TEST(Texture, LatticeTablesAndCacheMatchTheHashes) {
  for (int type = 0; type <= 8; ++type) {
    Texture plain;
    plain.type = static_cast<TextureType>(type);
    plain.seed = 1234 + type;
    plain.scale = 0.7;
    Texture tabled = plain;
    tabled.BuildTables(0, 3.0, 0, 2.0, size_t{1} << 22);
    ASSERT_TRUE(tabled.tables);
    EXPECT_GT(tabled.tables->entries(), 0u);
    EXPECT_GT(tabled.tables->batch.lanes, 0) << ToString(plain.type);
    NoiseCache cache;
    Rng rng(99 + type);
    int differ = 0, tabled_differ = 0;
    float worst = 0;
    for (int k = 0; k < 20000; ++k) {
      // Mostly inside [0, 3] x [0, 2], some outside; runs of neighbouring samples.
      const double u = -0.5 + 4.0 * rng.Uniform(), v = -0.5 + 3.0 * rng.Uniform();
      for (int s = 0; s < 4; ++s) {
        const double uu = u + 0.004 * s, vv = v + 0.001 * s;
        const Eigen::Vector3f ref = plain.Evaluate(uu, vv);
        differ += plain.Evaluate(uu, vv, &cache) != ref;
        for (const Eigen::Vector3f& c : {tabled.Evaluate(uu, vv), tabled.Evaluate(uu, vv, &cache)}) {
          worst = std::max(worst, (c - ref).cwiseAbs().maxCoeff());
          tabled_differ += c != ref;
        }
      }
    }
    EXPECT_EQ(differ, 0) << ToString(plain.type);
    EXPECT_LT(worst, 1e-3f) << ToString(plain.type);
    // (Most samples are inside the tables, where single precision rounds differently.)
    if (type == 0) {
      EXPECT_GT(tabled_differ, 20000) << "the batch was not used";
    }
  }
  // A table that would be too large is left out, and evaluation still works.
  Texture big;
  big.BuildTables(0, 1e4, 0, 1e4, 1000);
  ASSERT_TRUE(big.tables);
  EXPECT_EQ(big.tables->entries(), 0u);
  EXPECT_EQ(big.Evaluate(12.3, 45.6), Texture().Evaluate(12.3, 45.6));
}

// The shipped worlds' tables stay small (memory) and cover the surfaces.
TEST(Texture, ShippedWorldTablesAreBounded) {
  for (const char* name : {"corridor", "vicon_room", "machine_hall", "office_desk"}) {
    const World world = LoadWorld(test::WorldPath(name));
    size_t bytes = 0;
    for (const Primitive& p : world.primitives())
      if (p.texture.tables) bytes += p.texture.tables->bytes();
    std::printf("%-12s lattice tables: %.1f MB\n", name, bytes * 1e-6);
    EXPECT_GT(bytes, size_t{1} << 20) << name;
    EXPECT_LT(bytes, size_t{32} << 20) << name;
  }
}

}  // namespace
}  // namespace inspectmap::sim
