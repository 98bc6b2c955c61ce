// Triangle meshes in simulated worlds: OBJ/PLY loading, ray casting through the BVH
// (depth of a cube mesh against the analytic box), and bad-input errors with file:line.
#include "sim/mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "sim/render.h"
#include "sim/simulator.h"
#include "sim/world.h"
#include "sim_test_util.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap::sim {
namespace {

// Unit cube [-0.5, 0.5]^3: 8 vertices, 6 quads (fan-triangulated to 12 triangles),
// with vt/vn/usemtl noise an exporter writes, and index forms i, i/t, i//n, i/t/n.
const char kCubeObj[] =
    "# cube\nmtllib cube.mtl\no Cube\n"
    "v -0.5 -0.5 -0.5\nv 0.5 -0.5 -0.5\nv 0.5 0.5 -0.5\nv -0.5 0.5 -0.5\n"
    "v -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0.5 0.5 0.5\nv -0.5 0.5 0.5\n"
    "vt 0 0\nvn 0 0 1\nusemtl grey\ns off\n"
    "f 1 4 3 2\nf 5/1 6/1 7/1 8/1\nf 1//1 2//1 6//1 5//1\nf 2/1/1 3/1/1 7/1/1 6/1/1\n"
    "f -5 -1 -2 -6\nf 4 1 5 8\n";

// The same cube as PLY (header + vertex and face rows), ascii or binary.
std::string CubePly(const std::string& format) {
  const double v[8][3] = {{-0.5, -0.5, -0.5}, {0.5, -0.5, -0.5}, {0.5, 0.5, -0.5},
                          {-0.5, 0.5, -0.5},  {-0.5, -0.5, 0.5}, {0.5, -0.5, 0.5},
                          {0.5, 0.5, 0.5},    {-0.5, 0.5, 0.5}};
  const int f[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                       {1, 2, 6, 5}, {3, 7, 6, 2}, {3, 0, 4, 7}};
  std::string s = "ply\nformat " + format +
                  " 1.0\ncomment cube\nelement vertex 8\nproperty float x\nproperty float y\n"
                  "property float z\nproperty uchar red\nelement face 6\n"
                  "property list uchar int vertex_indices\nend_header\n";
  const bool big = format == "binary_big_endian";
  const auto put = [&](const void* p, int n) {
    unsigned char b[8];
    std::memcpy(b, p, n);
    for (int i = 0; i < n; ++i) s.push_back(static_cast<char>(b[big ? n - 1 - i : i]));
  };
  for (const auto& p : v) {
    if (format == "ascii") {
      s += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + " 7\n";
    } else {
      for (double c : p) {
        const float x = static_cast<float>(c);
        put(&x, 4);
      }
      s.push_back(7);
    }
  }
  for (const auto& q : f) {
    if (format == "ascii") {
      s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) +
           " " + std::to_string(q[3]) + "\n";
    } else {
      s.push_back(4);
      for (int i : q) put(&i, 4);
    }
  }
  return s;
}

// Depth [m] of a 96x72 pinhole camera at (-4, 0.3, 0.4) looking along world +x.
std::vector<float> DepthOf(const World& world) {
  RenderOptions ro;
  ro.pattern = "grid";
  ro.supersampling = 1;
  const auto camera = MakeCameraModel(CameraModelType::kPinhole, 96, 72, 60, 60, 47.5, 35.5);
  const CameraRays rays = MakeCameraRays(*camera, ro);
  Eigen::Matrix3d r;
  r.col(2) = Eigen::Vector3d(1, 0, 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(0) = r.col(1).cross(r.col(2));
  Frame f;
  RenderFrame(world, rays, SE3(SO3(r), Eigen::Vector3d(-4, 0.3, 0.4)), 1.0, ro, false, 0, true, &f);
  return f.depth_m;
}

TEST(Mesh, ObjAndPlyLoadTheSameCube) {
  inspectmap::test::TempDir dir;
  inspectmap::test::WriteText(dir / "cube.obj", kCubeObj);
  const TriangleMesh obj = LoadMesh(dir / "cube.obj");
  ASSERT_EQ(obj.vertices.size(), 8u);
  ASSERT_EQ(obj.faces.size(), 12u);
  for (const std::string format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    inspectmap::test::WriteText(dir / (format + ".PLY"), CubePly(format));
    const TriangleMesh ply = LoadMesh(dir / (format + ".PLY"));
    ASSERT_EQ(ply.vertices.size(), 8u) << format;
    ASSERT_EQ(ply.faces.size(), 12u) << format;
    for (size_t i = 0; i < 8; ++i)
      EXPECT_LT((ply.vertices[i] - obj.vertices[i]).norm(), 1e-6) << format;
    for (size_t i = 0; i < 12; ++i) EXPECT_EQ(ply.faces[i], obj.faces[i]) << format << " " << i;
  }
}

TEST(Mesh, CubeMeshDepthMatchesAnalyticBox) {
  inspectmap::test::TempDir dir;
  inspectmap::test::WriteText(dir / "meshes/cube.obj", kCubeObj);
  // Axis-aligned: cube of 1.2 m at (0.3, 0.2, 0.1): its -x face is at x = -0.3, so
  // the depth along the optical axis (world x) is 3.7 m wherever the cube is seen.
  const World aligned = ParseWorld(
      "primitives:\n"
      "  - {type: mesh, file: meshes/cube.obj, texture: {type: bricks},\n"
      "     transform: {scale: 1.2, translation: [0.3, 0.2, 0.1]}}\n",
      (dir / "world.yaml").string());
  EXPECT_EQ(aligned.primitives().size(), 12u);
  const std::vector<float> d = DepthOf(aligned);
  int seen = 0;
  for (float z : d)
    if (z > 0) {
      ++seen;
      EXPECT_NEAR(z, 3.7, 1e-5);
    }
  // The face spans 1.2 m at 3.7 m: 60 * 1.2 / 3.7 = 19.5 px square.
  EXPECT_NEAR(seen, 19.5 * 19.5, 40);
  // Rotated by 30 deg of yaw (two faces seen at once): the same depth as the analytic
  // box primitive of the same pose, pixel by pixel.
  const World rotated = ParseWorld(
      "primitives:\n"
      "  - {type: mesh, file: meshes/cube.obj,\n"
      "     transform: {scale: 1.2, rotation_deg: [0, 0, 30], translation: [0.3, 0.2, 0.1]}}\n",
      (dir / "world.yaml").string());
  const World box = ParseWorld(
      "primitives:\n  - {type: box, center: [0.3, 0.2, 0.1], size: [1.2, 1.2, 1.2], yaw_deg: 30}\n",
      "box.yaml");
  const std::vector<float> dm = DepthOf(rotated), db = DepthOf(box);
  int both = 0, differ = 0;
  for (size_t i = 0; i < dm.size(); ++i) {
    if (dm[i] > 0 && db[i] > 0) {
      ++both;
      EXPECT_NEAR(dm[i], db[i], 1e-5) << i;
    } else if ((dm[i] > 0) != (db[i] > 0)) {
      ++differ;  // only a ray exactly on the silhouette could disagree
    }
  }
  std::printf("cube mesh: %d px at 3.7 m; rotated: %d px compared with the box, %d differ\n",
              seen, both, differ);
  EXPECT_GT(both, 400);
  EXPECT_LE(differ, 2);
}

TEST(Mesh, WorldWithMeshIsCopiedIntoTheRun) {
  inspectmap::test::TempDir dir;
  inspectmap::test::WriteText(dir / "meshes/cube.obj", kCubeObj);
  inspectmap::test::WriteText(
      dir / "world.yaml",
      "primitives:\n"
      "  - {type: box, center: [0, 0, 1.5], size: [8, 8, 3], texture: {type: panels}}\n"
      "  - {type: mesh, file: meshes/cube.obj, texture: {type: checker, scale: 0.1},\n"
      "     transform: {translation: [1.5, 0, 1]}, repeat: {count: 3, step: [0, 1, 0]}}\n");
  EXPECT_EQ(LoadWorld(dir / "world.yaml").primitives().size(), 1u + 3 * 12);
  ScenarioOptions o = test::SmallScenario("euroc", 0.4);
  o.world = (dir / "world.yaml").string();
  o.trajectory.waypoints = {-2, -0.5, 1.2, 0, -1.5, 0.5, 1.2, 10};
  Simulate(o, dir / "run");
  EXPECT_TRUE(std::filesystem::exists(dir / "run/meshes/cube.obj"));
  EXPECT_EQ(LoadWorld(dir / "run/world.yaml").primitives().size(), 1u + 3 * 12);
}

void ExpectError(const std::filesystem::path& file, int line, const std::string& what) {
  try {
    LoadMesh(file);
    FAIL() << "no error for " << file;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(Mesh, BadInputNamesFileAndLine) {
  inspectmap::test::TempDir dir;
  ExpectError(dir / "missing.obj", 0, "does not exist");
  inspectmap::test::WriteText(dir / "index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  ExpectError(dir / "index.obj", 4, "face index 4 outside the 3 vertices");
  inspectmap::test::WriteText(dir / "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  ExpectError(dir / "zero.obj", 4, "face index 0");
  inspectmap::test::WriteText(dir / "number.obj", "v 0 0 0\nv 1 x 0\n");
  ExpectError(dir / "number.obj", 2, "vertex needs 3 numbers");
  inspectmap::test::WriteText(dir / "two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
  ExpectError(dir / "two.obj", 3, "at least 3 vertices");
  inspectmap::test::WriteText(dir / "cube.stl", "solid\n");
  ExpectError(dir / "cube.stl", 0, "unknown mesh format");
  std::string ply = CubePly("ascii");
  ply.replace(ply.find("4 0 3 2 1"), 9, "4 0 3 2 9");
  inspectmap::test::WriteText(dir / "index.ply", ply);
  ExpectError(dir / "index.ply", 20, "face index 9 outside the 8 vertices");
  inspectmap::test::WriteText(dir / "header.ply", "ply\nformat ascii 1.0\nelement vertex x\n");
  ExpectError(dir / "header.ply", 3, "bad element line");
  std::string bin = CubePly("binary_little_endian");
  inspectmap::test::WriteText(dir / "short.ply", bin.substr(0, bin.size() - 5));
  ExpectError(dir / "short.ply", 0, "truncated");
  // Through the world YAML: the mesh file's error, not the world's.
  inspectmap::test::WriteText(dir / "world.yaml",
                              "primitives:\n  - {type: mesh, file: index.obj}\n");
  try {
    LoadWorld(dir / "world.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "index.obj").string());
    EXPECT_EQ(e.line(), 4);
  }
  EXPECT_THROW(ParseWorld("primitives:\n  - {type: mesh}\n", "w.yaml"), InputError);
  EXPECT_THROW(ParseWorld("primitives:\n  - {type: mesh, file: a.obj, scale: 2}\n", "w.yaml"),
               InputError);
}

}  // namespace
}  // namespace inspectmap::sim
