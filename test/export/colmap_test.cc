// COLMAP export checked by COLMAP itself: `colmap model_analyzer` prints the same
// counts as ours for the text and the binary model, and `colmap model_converter`
// turns our binary model into text equal (numerically) to our text model. Skipped when
// Debian's colmap is not installed.
#include "export/colmap.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "export/export.h"
#include "room_map.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

using test::TempDir;

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

bool HaveColmap() {
  return std::string(COLMAP_EXECUTABLE).find("NOTFOUND") == std::string::npos &&
         std::filesystem::exists(COLMAP_EXECUTABLE);
}

std::string RunColmap(const std::string& args, int* code) {
  const std::string cmd = std::string(COLMAP_EXECUTABLE) + " " + args + " 2>&1";
  std::string out;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

// "Key: value" lines of model_analyzer.
std::map<std::string, double> Analyze(const std::filesystem::path& dir) {
  int code = -1;
  const std::string out = RunColmap("model_analyzer --path " + dir.string(), &code);
  EXPECT_EQ(code, 0) << out;
  std::map<std::string, double> values;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    const size_t colon = line.find(": ");
    if (colon == std::string::npos) continue;
    try {
      values[line.substr(0, colon)] = std::stod(line.substr(colon + 2));
    } catch (...) {
    }
  }
  return values;
}

void ExpectAnalyzerAgrees(const std::filesystem::path& dir, const ColmapSummary& s) {
  const auto v = Analyze(dir);
  ASSERT_TRUE(v.count("Cameras") && v.count("Points") && v.count("Observations")) << dir;
  EXPECT_EQ(v.at("Cameras"), s.cameras);
  EXPECT_EQ(v.at("Images"), s.images);
  EXPECT_EQ(v.at("Registered images"), s.images);
  EXPECT_EQ(v.at("Points"), s.points);
  EXPECT_EQ(v.at("Observations"), s.observations);
  EXPECT_NEAR(v.at("Mean track length"), s.mean_track_length, 2e-6);
  EXPECT_NEAR(v.at("Mean observations per image"), s.mean_observations_per_image, 2e-6);
  EXPECT_NEAR(v.at("Mean reprojection error"), s.mean_reprojection_error, 2e-6);
}

// Non-comment lines of a COLMAP text file split into tokens, keyed by their first
// token (the id) and, for images.txt, paired with the POINTS2D line.
std::map<std::string, std::vector<std::string>> ReadModelText(const std::filesystem::path& file,
                                                              bool two_lines) {
  std::ifstream in(file);
  std::map<std::string, std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::vector<std::string> tokens;
    for (std::string t; s >> t;) tokens.push_back(t);
    if (two_lines) {
      std::string second;
      std::getline(in, second);
      std::istringstream s2(second);
      for (std::string t; s2 >> t;) tokens.push_back(t);
    }
    rows[tokens.at(0)] = tokens;
  }
  return rows;
}

void ExpectSameText(const std::filesystem::path& a, const std::filesystem::path& b,
                    bool two_lines) {
  const auto ra = ReadModelText(a, two_lines), rb = ReadModelText(b, two_lines);
  ASSERT_EQ(ra.size(), rb.size()) << a;
  for (const auto& [id, ta] : ra) {
    ASSERT_TRUE(rb.count(id)) << id;
    const auto& tb = rb.at(id);
    ASSERT_EQ(ta.size(), tb.size()) << a << " id " << id;
    for (size_t i = 0; i < ta.size(); ++i) {
      char* end_a = nullptr;
      char* end_b = nullptr;
      const double x = std::strtod(ta[i].c_str(), &end_a), y = std::strtod(tb[i].c_str(), &end_b);
      if (*end_a == '\0' && *end_b == '\0')
        EXPECT_NEAR(x, y, 1e-9 * std::max(1.0, std::abs(x))) << a << " id " << id << " item " << i;
      else
        EXPECT_EQ(ta[i], tb[i]) << a << " id " << id << " item " << i;
    }
  }
}

TEST(ColmapExport, CountsMatchTheMap) {
  TempDir dir;
  const test::RoomSpec spec;
  const Map map = test::MakeRoomMap(dir / "room", spec);
  const ColmapSummary s = SummariseColmapModel(map, {});
  EXPECT_EQ(s.cameras, 1);
  EXPECT_EQ(s.images, spec.keyframes);
  EXPECT_EQ(s.points, static_cast<int64_t>(map.points.size()));
  int64_t obs = 0;
  for (const MapPoint& p : map.points) obs += static_cast<int64_t>(p.observations.size());
  EXPECT_EQ(s.observations, obs);
  EXPECT_GT(s.mean_track_length, 1.5);  // the keyframes overlap
  // Every keypoint is displaced by +-0.25 px in x and y from the projection.
  EXPECT_NEAR(s.mean_reprojection_error, 0.25 * std::sqrt(2.0), 3e-5);
  // min_track_length drops the single-view points.
  ColmapOptions o;
  o.min_track_length = 2;
  int64_t multi = 0;
  for (const MapPoint& p : map.points) multi += p.observations.size() >= 2;
  EXPECT_EQ(SummariseColmapModel(map, o).points, multi);
}

TEST(ColmapExport, TextFormatDetails) {
  TempDir dir;
  const Map map = test::MakeRoomMap(dir / "room", test::RoomSpec{});
  ExportMap(map, {"colmap"}, dir / "out", ExportOptions{});
  const std::string cameras = ReadFile(dir / "out/colmap/cameras.txt");
  // fx fy cx cy with the principal point in COLMAP's convention (+0.5 px).
  EXPECT_NE(cameras.find("\n1 PINHOLE 160 120 100 100 80 60\n"), std::string::npos) << cameras;
  const auto images = ReadModelText(dir / "out/colmap/images.txt", true);
  ASSERT_EQ(images.size(), map.keyframes.size());
  const auto& first = images.at("1");
  // QW QX QY QZ TX TY TZ = T_cam_world of keyframe 0.
  const SE3 cw = map.keyframes[0].T_world_cam.inverse();
  Eigen::Quaterniond q(std::stod(first[1]), std::stod(first[2]), std::stod(first[3]),
                       std::stod(first[4]));
  EXPECT_NEAR(std::abs(q.dot(cw.quaternion())), 1.0, 1e-12);
  EXPECT_NEAR(std::stod(first[5]), cw.translation().x(), 1e-12);
  EXPECT_NEAR(std::stod(first[7]), cw.translation().z(), 1e-12);
  EXPECT_EQ(first[8], "1");
  EXPECT_EQ(first[9], map.keyframes[0].image_path);
  // POINTS2D: three numbers per keypoint, the lone keypoint has -1.
  EXPECT_EQ(first.size() - 10, 3 * map.keyframes[0].keypoints.size());
  int minus_one = 0;
  for (size_t i = 12; i < first.size(); i += 3) minus_one += first[i] == "-1";
  EXPECT_EQ(minus_one, 1);
  // No trailing spaces (COLMAP's reader splits on single spaces).
  for (const char* f : {"cameras.txt", "images.txt", "points3D.txt"}) {
    std::ifstream in(dir / "out/colmap" / f);
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty() && line[0] == '#') continue;
      EXPECT_TRUE(line.empty() || line.back() != ' ') << f << ": '" << line << "'";
      EXPECT_EQ(line.find("  "), std::string::npos) << f;
    }
  }
}

TEST(ColmapExport, ColmapReadsOurModels) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap not found (COLMAP_EXECUTABLE)";
  TempDir dir;
  const Map map = test::MakeRoomMap(dir / "room", test::RoomSpec{});
  const ExportReport r = ExportMap(map, {"colmap"}, dir / "out", ExportOptions{});
  const ColmapSummary& s = r.colmap;
  ASSERT_GT(s.points, 300);
  ExpectAnalyzerAgrees(dir / "out/colmap", s);
  ExpectAnalyzerAgrees(dir / "out/colmap_bin", s);
  std::printf(
      "colmap model_analyzer: %lld cameras, %lld images, %lld points, %lld observations, "
      "track %.4f, %.4f obs/image, error %.4f px\n",
      (long long)s.cameras, (long long)s.images, (long long)s.points, (long long)s.observations,
      s.mean_track_length, s.mean_observations_per_image, s.mean_reprojection_error);
  // Binary -> text by COLMAP equals our text export.
  std::filesystem::create_directories(dir / "converted");
  int code = -1;
  const std::string out =
      RunColmap("model_converter --input_path " + (dir / "out/colmap_bin").string() +
                    " --output_path " + (dir / "converted").string() + " --output_type TXT",
                &code);
  ASSERT_EQ(code, 0) << out;
  ExpectSameText(dir / "out/colmap/cameras.txt", dir / "converted/cameras.txt", false);
  ExpectSameText(dir / "out/colmap/images.txt", dir / "converted/images.txt", true);
  ExpectSameText(dir / "out/colmap/points3D.txt", dir / "converted/points3D.txt", false);
}

TEST(ColmapExport, DistortedCameraModels) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap not found (COLMAP_EXECUTABLE)";
  TempDir dir;
  Map map = test::MakeRoomMap(dir / "room", test::RoomSpec{});
  const std::vector<std::pair<std::string, std::vector<double>>> models = {
      {"radtan", {-0.28, 0.07, 0.0002, 1.8e-5}},
      {"radtan", {-0.28, 0.07, 0.0002, 1.8e-5, 0.01}},
      {"equidistant", {0.01, -0.002, 0.0003, -1e-5}}};
  const char* names[] = {"OPENCV", "FULL_OPENCV", "OPENCV_FISHEYE"};
  for (size_t i = 0; i < models.size(); ++i) {
    map.cameras[0].model = models[i].first;
    map.cameras[0].distortion = models[i].second;
    const auto out = dir / ("m" + std::to_string(i));
    const ExportReport r = ExportMap(map, {"colmap"}, out, ExportOptions{});
    EXPECT_NE(ReadFile(out / "colmap/cameras.txt").find(std::string(" ") + names[i] + " "),
              std::string::npos);
    ExpectAnalyzerAgrees(out / "colmap", r.colmap);
    ExpectAnalyzerAgrees(out / "colmap_bin", r.colmap);
  }
}

TEST(ColmapExport, BadImageNamesAreInputErrors) {
  TempDir dir;
  Map map = test::MakeRoomMap(dir / "room", test::RoomSpec{});
  map.keyframes[2].image_path = "my images/002.png";
  try {
    ExportMap(map, {"colmap"}, dir / "out", ExportOptions{});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("spaces"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out/colmap"));
}

}  // namespace
}  // namespace inspectmap
