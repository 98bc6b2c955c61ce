// The map data model and its binary file: round trip, and every kind of bad file
// (truncated, wrong magic, wrong version, impossible counts, flipped bytes) rejected
// with the file name and the byte offset.
#include "map/map.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "support/test_support.h"
#include "util/binary_io.h"
#include "util/error.h"

namespace inspectmap {
namespace {

using test::TempDir;

Map SampleMap() {
  Map m;
  MapCamera c;
  c.id = 7;
  c.model = "radtan";
  c.width = 752;
  c.height = 480;
  c.fx = 458.654;
  c.fy = 457.296;
  c.cx = 367.215;
  c.cy = 248.375;
  c.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  m.cameras.push_back(c);
  MapCamera d;
  d.id = 8;
  m.cameras.push_back(d);
  for (int k = 0; k < 3; ++k) {
    MapKeyframe kf;
    kf.id = 10 + k;
    kf.t_ns = 1403636580838555648LL + k * 50'000'000LL;
    kf.camera_id = k == 2 ? 8 : 7;
    kf.T_world_cam =
        SE3::Exp((SE3::Tangent() << 0.1 * k, -0.2, 0.3, 0.01 * k, 0.5, -0.25).finished());
    kf.image_path = "cam0/data/" + std::to_string(k) + ".png";
    kf.depth_path = k == 1 ? "" : "depth0/" + std::to_string(k) + ".png";
    kf.depth_scale = 1000.0 + k;
    for (int i = 0; i < 4; ++i) {
      MapKeypoint kp;
      kp.u = 10.25f * i + k;
      kp.v = 20.5f + i;
      kp.depth_m = i == 3 ? 0.0f : 1.5f + 0.1f * i;
      kp.octave = i % 3;
      kp.point_id = i < 2 ? i + 1 : -1;
      kf.keypoints.push_back(kp);
      if (k == 2 && i == 0) {  // a constraint to keyframe 10 (version 2)
        kf.constraint_reference = 10;
        kf.reference_from_this = SE3::Exp((SE3::Tangent() << 0.1, 0.2, -0.3, 0.01, 0.02, 0.03).finished());
        for (int r = 0; r < 6; ++r)
          for (int c = 0; c < 6; ++c) kf.constraint_information(r, c) = r == c ? 100.0 + r : 0.5;
      }
      if (k == 1) {  // one keyframe with keypoint descriptors (version 2)
        std::array<uint8_t, 32> d{};
        for (int b = 0; b < 32; ++b) d[static_cast<size_t>(b)] = static_cast<uint8_t>(7 * i + b);
        kf.descriptors.push_back(d);
      }
    }
    m.keyframes.push_back(kf);
  }
  for (int i = 0; i < 2; ++i) {
    MapPoint p;
    p.id = i + 1;
    p.position = Eigen::Vector3d(1.0 / 3.0 + i, -2.5e-7, 1e5 * i);
    p.rgb = {static_cast<uint8_t>(10 + i), 200, 255};
    for (int j = 0; j < 32; ++j) p.descriptor[j] = static_cast<uint8_t>(j * 7 + i);
    p.error_px = 0.125 * (i + 1);
    for (int k = 0; k < 3; ++k) p.observations.push_back({10 + k, i});
    m.points.push_back(p);
  }
  m.lines.push_back({5, {0, 0, 0}, {1, 2, 3}});
  m.metadata["dataset"] = "/data/MH_01_easy";
  m.metadata["config_hash"] = "abc123";
  return m;
}

void ExpectEqual(const Map& a, const Map& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    const MapCamera &x = a.cameras[i], &y = b.cameras[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.model, y.model);
    EXPECT_EQ(x.width, y.width);
    EXPECT_EQ(x.height, y.height);
    EXPECT_EQ(x.fx, y.fx);
    EXPECT_EQ(x.fy, y.fy);
    EXPECT_EQ(x.cx, y.cx);
    EXPECT_EQ(x.cy, y.cy);
    EXPECT_EQ(x.distortion, y.distortion);
  }
  ASSERT_EQ(a.keyframes.size(), b.keyframes.size());
  for (size_t i = 0; i < a.keyframes.size(); ++i) {
    const MapKeyframe &x = a.keyframes[i], &y = b.keyframes[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.t_ns, y.t_ns);
    EXPECT_EQ(x.camera_id, y.camera_id);
    EXPECT_MATRIX_NEAR(x.T_world_cam.matrix(), y.T_world_cam.matrix(), 1e-15);
    EXPECT_EQ(x.image_path, y.image_path);
    EXPECT_EQ(x.depth_path, y.depth_path);
    EXPECT_EQ(x.depth_scale, y.depth_scale);
    ASSERT_EQ(x.keypoints.size(), y.keypoints.size());
    EXPECT_EQ(x.descriptors, y.descriptors);
    EXPECT_EQ(x.constraint_reference, y.constraint_reference);
    EXPECT_EQ(x.reference_from_this.translation(), y.reference_from_this.translation());
    EXPECT_EQ(x.constraint_information, y.constraint_information);
    for (size_t j = 0; j < x.keypoints.size(); ++j) {
      EXPECT_EQ(x.keypoints[j].u, y.keypoints[j].u);
      EXPECT_EQ(x.keypoints[j].v, y.keypoints[j].v);
      EXPECT_EQ(x.keypoints[j].depth_m, y.keypoints[j].depth_m);
      EXPECT_EQ(x.keypoints[j].octave, y.keypoints[j].octave);
      EXPECT_EQ(x.keypoints[j].point_id, y.keypoints[j].point_id);
    }
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) {
    const MapPoint &x = a.points[i], &y = b.points[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.position, y.position);
    EXPECT_EQ(x.rgb, y.rgb);
    EXPECT_EQ(x.descriptor, y.descriptor);
    EXPECT_EQ(x.error_px, y.error_px);
    ASSERT_EQ(x.observations.size(), y.observations.size());
    for (size_t j = 0; j < x.observations.size(); ++j) {
      EXPECT_EQ(x.observations[j].keyframe_id, y.observations[j].keyframe_id);
      EXPECT_EQ(x.observations[j].keypoint_index, y.observations[j].keypoint_index);
    }
  }
  ASSERT_EQ(a.lines.size(), b.lines.size());
  for (size_t i = 0; i < a.lines.size(); ++i) {
    EXPECT_EQ(a.lines[i].id, b.lines[i].id);
    EXPECT_EQ(a.lines[i].start, b.lines[i].start);
    EXPECT_EQ(a.lines[i].end, b.lines[i].end);
  }
  EXPECT_EQ(a.metadata, b.metadata);
}

std::string ReadBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void WriteBytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The InputError of reading `bytes`, or FAIL.
InputError ReadError(const TempDir& dir, const std::string& bytes) {
  const auto path = dir / "bad.bin";
  WriteBytes(path, bytes);
  try {
    ReadMap(path);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "ReadMap accepted a bad file of " << bytes.size() << " bytes";
  return InputError("none");
}

void PutU64(std::string* bytes, size_t at, uint64_t v) {
  for (int i = 0; i < 8; ++i) (*bytes)[at + i] = static_cast<char>((v >> (8 * i)) & 0xFF);
}

TEST(MapFile, RoundTripIsExact) {
  TempDir dir;
  const Map m = SampleMap();
  m.Validate();
  WriteMap(m, dir / "map.bin");
  const Map r = ReadMap(dir / "map.bin");
  ExpectEqual(m, r);
  // Writing the read map gives the same bytes.
  WriteMap(r, dir / "again.bin");
  EXPECT_EQ(ReadBytes(dir / "map.bin"), ReadBytes(dir / "again.bin"));
  // Header: magic, version 2, little endian.
  const std::string bytes = ReadBytes(dir / "map.bin");
  EXPECT_EQ(bytes.substr(0, 8), std::string("IMMAP\0\0\0", 8));
  EXPECT_EQ(bytes[8], 2);
  EXPECT_EQ(bytes[9], 0);
  // No temporary file is left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    files += e.is_regular_file();
  EXPECT_EQ(files, 2);
}

// Version 1 files (before keypoint descriptors) still read: one keyframe, no points.
TEST(MapFile, VersionOneFilesRead) {
  TempDir dir;
  Map m = SampleMap();
  m.keyframes.resize(1);
  m.points.clear();
  m.lines.clear();
  m.metadata.clear();
  m.keyframes[0].descriptors.clear();
  for (MapKeypoint& kp : m.keyframes[0].keypoints) kp.point_id = -1;
  WriteMap(m, dir / "v2.bin");
  std::string bytes = ReadBytes(dir / "v2.bin");
  // Drop the keyframe's descriptor flag and constraint reference (the 9 bytes before
  // the checksum), say version 1.
  bytes.erase(bytes.size() - 13, 13);
  bytes[8] = 1;
  const uint32_t crc = Crc32(bytes.data(), bytes.size());
  for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<char>((crc >> (8 * i)) & 0xFF));
  std::ofstream(dir / "v1.bin", std::ios::binary) << bytes;
  ExpectEqual(m, ReadMap(dir / "v1.bin"));
}

TEST(MapFile, EmptyMapRoundTrips) {
  TempDir dir;
  WriteMap(Map{}, dir / "empty.bin");
  const Map r = ReadMap(dir / "empty.bin");
  EXPECT_TRUE(r.cameras.empty() && r.keyframes.empty() && r.points.empty() && r.lines.empty());
  EXPECT_EQ(std::filesystem::file_size(dir / "empty.bin"), 8u + 4 + 4 + 5 * 8 + 4);
}

TEST(MapFile, TruncatedFilesNameFileAndOffset) {
  TempDir dir;
  WriteMap(SampleMap(), dir / "map.bin");
  const std::string bytes = ReadBytes(dir / "map.bin");
  ASSERT_GT(bytes.size(), 600u);
  for (size_t n :
       {size_t{0}, size_t{5}, size_t{8}, size_t{11}, size_t{30}, size_t{64}, size_t{65},
        size_t{150}, size_t{333}, bytes.size() / 2, bytes.size() - 5, bytes.size() - 1}) {
    const InputError e = ReadError(dir, bytes.substr(0, n));
    EXPECT_EQ(e.file(), (dir / "bad.bin").string()) << n;
    const std::string what = e.what();
    EXPECT_NE(what.find("at byte "), std::string::npos) << n << ": " << what;
    // The offset named is inside the truncated file.
    const size_t at = what.find("at byte ");
    if (at != std::string::npos) {
      EXPECT_LE(std::stoull(what.substr(at + 8)), n) << what;
    }
  }
  // Cutting inside the lists names the truncation (or the count that cannot fit).
  const std::string what = ReadError(dir, bytes.substr(0, bytes.size() / 2)).what();
  EXPECT_TRUE(what.find("truncated") != std::string::npos) << what;
}

TEST(MapFile, WrongMagicAndVersion) {
  TempDir dir;
  WriteMap(SampleMap(), dir / "map.bin");
  const std::string good = ReadBytes(dir / "map.bin");
  std::string bad = good;
  bad[1] = 'X';
  EXPECT_NE(std::string(ReadError(dir, bad).what()).find("at byte 0: not an inspectmap map"),
            std::string::npos);
  EXPECT_NE(std::string(ReadError(dir, "ply\nformat ascii 1.0\n").what()).find("magic"),
            std::string::npos);
  bad = good;
  bad[8] = 3;  // version 3
  const std::string what = ReadError(dir, bad).what();
  EXPECT_NE(what.find("at byte 8: unsupported map file version 3"), std::string::npos) << what;
  bad[8] = 0;  // version 0
  EXPECT_NE(std::string(ReadError(dir, bad).what()).find("version 0"), std::string::npos);
}

TEST(MapFile, ImpossibleCountsAreRejectedBeforeAllocating) {
  TempDir dir;
  WriteMap(SampleMap(), dir / "map.bin");
  const std::string good = ReadBytes(dir / "map.bin");
  // Header counts at 16 (cameras), 24 (keyframes), 32 (points), 40 (lines), 48 (metadata).
  for (size_t at : {16, 24, 32, 40, 48}) {
    std::string bad = good;
    PutU64(&bad, at, 1ull << 60);
    const std::string what = ReadError(dir, bad).what();
    EXPECT_NE(what.find("at byte " + std::to_string(at) + ": bad count"), std::string::npos)
        << what;
  }
  // A keypoint count inside the first keyframe (after its fixed fields and strings).
  std::string bad = good;
  const Map m = SampleMap();
  size_t at = 56;  // after the header
  for (const MapCamera& c : m.cameras)
    at += 4 + 4 + c.model.size() + 4 + 4 + 32 + 4 + 8 * c.distortion.size();
  at += 8 + 8 + 4 + 56 + 4 + m.keyframes[0].image_path.size() + 4 +
        m.keyframes[0].depth_path.size() + 8;
  PutU64(&bad, at, 1ull << 40);
  const std::string what = ReadError(dir, bad).what();
  EXPECT_NE(what.find("at byte " + std::to_string(at) + ": bad count"), std::string::npos) << what;
}

TEST(MapFile, FlippedBytesAreCaught) {
  TempDir dir;
  WriteMap(SampleMap(), dir / "map.bin");
  const std::string good = ReadBytes(dir / "map.bin");
  // Every single-byte corruption after the header is rejected (checksum, a non-finite
  // number, a bad count or a failed validation), never read silently.
  int rejected = 0, tried = 0;
  for (size_t i = 56; i < good.size(); i += 7) {
    std::string bad = good;
    bad[i] = static_cast<char>(bad[i] ^ 0x5A);
    ++tried;
    try {
      ReadMap((WriteBytes(dir / "flip.bin", bad), dir / "flip.bin"));
    } catch (const InputError& e) {
      ++rejected;
      EXPECT_EQ(e.file(), (dir / "flip.bin").string());
    }
  }
  EXPECT_EQ(rejected, tried);
  std::string bad = good;
  bad[good.size() - 40] ^= 1;  // inside the metadata text
  EXPECT_NE(std::string(ReadError(dir, bad).what()).find("checksum mismatch"), std::string::npos);
  // A trailing byte shifts the checksum: reported as unexpected bytes.
  EXPECT_NE(std::string(ReadError(dir, good + "x").what()).find("corrupt"), std::string::npos);
}

TEST(MapFile, MissingFile) {
  TempDir dir;
  try {
    ReadMap(dir / "nope.bin");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "nope.bin").string());
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
}

TEST(MapValidate, RejectsInconsistentMaps) {
  auto expect_error = [](const Map& m, const std::string& text) {
    try {
      m.Validate();
      ADD_FAILURE() << "accepted: " << text;
    } catch (const RuntimeError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  Map m = SampleMap();
  EXPECT_NO_THROW(m.Validate());
  m.cameras[1].id = 7;
  expect_error(m, "camera id 7 repeats");
  m = SampleMap();
  m.keyframes[1].id = 10;
  expect_error(m, "keyframe id 10 repeats");
  m = SampleMap();
  m.keyframes[0].camera_id = 99;
  expect_error(m, "names camera 99");
  m = SampleMap();
  m.points[1].id = 1;
  expect_error(m, "point id 1 repeats");
  m = SampleMap();
  m.points[0].observations[0].keyframe_id = 42;
  expect_error(m, "keyframe 42");
  m = SampleMap();
  m.points[0].observations[0].keypoint_index = 4;
  expect_error(m, "keypoint 4 of keyframe 10, which has 4 keypoints");
  m = SampleMap();
  m.points[1].observations[0].keypoint_index = 0;  // point 1 observes it already
  expect_error(m, "observed by points 1 and 2");
  m = SampleMap();
  m.lines.push_back(m.lines[0]);
  expect_error(m, "line id 5 repeats");
  // Ids the keyframe core's id-indexed working map cannot hold.
  m = SampleMap();
  m.points[0].id = int64_t{1} << 40;
  expect_error(m, "point id 1099511627776 outside [0, 2^27)");
  m = SampleMap();
  m.keyframes[0].id = -3;
  expect_error(m, "keyframe id -3 outside [0, 2^27)");
  EXPECT_EQ(SampleMap().FindKeyframe(11)->camera_id, 7);
  EXPECT_EQ(SampleMap().FindKeyframe(99), nullptr);
  EXPECT_EQ(SampleMap().FindCamera(8)->width, 0);
}

TEST(MapFile, InconsistentMapIsAnInputErrorOnRead) {
  TempDir dir;
  Map m = SampleMap();
  m.points[0].observations[0].keyframe_id = 42;
  WriteMap(m, dir / "map.bin");  // writing does not validate
  try {
    ReadMap(dir / "map.bin");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "map.bin").string());
    EXPECT_NE(std::string(e.what()).find("keyframe 42"), std::string::npos);
  }
}

}  // namespace
}  // namespace inspectmap
