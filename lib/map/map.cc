#include "map/map.h"

#include "util/id_map.h"

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "util/atomic_file.h"
#include "util/binary_io.h"
#include "util/error.h"

namespace inspectmap {

// ---------------------------------------------------------------- Map queries

const MapCamera* Map::FindCamera(int id) const {
  for (const MapCamera& c : cameras)
    if (c.id == id) return &c;
  return nullptr;
}

const MapKeyframe* Map::FindKeyframe(int64_t id) const {
  for (const MapKeyframe& k : keyframes)
    if (k.id == id) return &k;
  return nullptr;
}

void Map::Validate() const {
  std::set<int> camera_ids;
  for (const MapCamera& c : cameras)
    if (!camera_ids.insert(c.id).second)
      throw RuntimeError("map: camera id " + std::to_string(c.id) + " repeats");
  std::unordered_map<int64_t, const MapKeyframe*> kf_by_id;
  // (The keyframe core indexes its working map by id: util/id_map.h.)
  constexpr int64_t kMaxId = kIdMapMaxId;
  for (const MapKeyframe& k : keyframes) {
    if (k.id < 0 || k.id >= kMaxId)
      throw RuntimeError("map: keyframe id " + std::to_string(k.id) + " outside [0, 2^27)");
    if (!kf_by_id.emplace(k.id, &k).second)
      throw RuntimeError("map: keyframe id " + std::to_string(k.id) + " repeats");
    if (!k.descriptors.empty() && k.descriptors.size() != k.keypoints.size())
      throw RuntimeError("map: keyframe " + std::to_string(k.id) + " has " + std::to_string(k.descriptors.size()) +
                         " descriptors for " + std::to_string(k.keypoints.size()) + " keypoints");
    if (!camera_ids.count(k.camera_id))
      throw RuntimeError("map: keyframe " + std::to_string(k.id) + " names camera " +
                         std::to_string(k.camera_id) + ", which the map does not have");
  }
  for (const MapKeyframe& k : keyframes)
    if (k.constraint_reference >= 0 && !kf_by_id.count(k.constraint_reference))
      throw RuntimeError("map: keyframe " + std::to_string(k.id) + " is constrained to keyframe " +
                         std::to_string(k.constraint_reference) + ", which the map does not have");
  std::unordered_set<int64_t> point_ids;
  point_ids.reserve(points.size());
  // Per keyframe: keypoint index -> observing point id (kNone: none yet).
  constexpr int64_t kNone = std::numeric_limits<int64_t>::min();
  std::unordered_map<int64_t, std::vector<int64_t>> observed_by;
  for (const MapKeyframe& k : keyframes) observed_by[k.id].assign(k.keypoints.size(), kNone);
  for (const MapPoint& p : points) {
    if (p.id < 0 || p.id >= kMaxId)
      throw RuntimeError("map: point id " + std::to_string(p.id) + " outside [0, 2^27)");
    if (!point_ids.insert(p.id).second)
      throw RuntimeError("map: point id " + std::to_string(p.id) + " repeats");
    for (const MapObservation& o : p.observations) {
      const auto it = kf_by_id.find(o.keyframe_id);
      if (it == kf_by_id.end())
        throw RuntimeError("map: point " + std::to_string(p.id) + " is observed by keyframe " +
                           std::to_string(o.keyframe_id) + ", which the map does not have");
      if (o.keypoint_index < 0 ||
          static_cast<size_t>(o.keypoint_index) >= it->second->keypoints.size())
        throw RuntimeError("map: point " + std::to_string(p.id) + " names keypoint " +
                           std::to_string(o.keypoint_index) + " of keyframe " +
                           std::to_string(o.keyframe_id) + ", which has " +
                           std::to_string(it->second->keypoints.size()) + " keypoints");
      int64_t& slot = observed_by[o.keyframe_id][o.keypoint_index];
      if (slot != kNone)
        throw RuntimeError("map: keypoint " + std::to_string(o.keypoint_index) + " of keyframe " +
                           std::to_string(o.keyframe_id) + " is observed by points " +
                           std::to_string(slot) + " and " + std::to_string(p.id));
      slot = p.id;
    }
  }
  std::unordered_set<int64_t> line_ids;
  for (const MapLine& l : lines)
    if (!line_ids.insert(l.id).second)
      throw RuntimeError("map: line id " + std::to_string(l.id) + " repeats");
}

// ---------------------------------------------------------------- file format
namespace {

constexpr char kMagic[8] = {'I', 'M', 'M', 'A', 'P', '\0', '\0', '\0'};

// Smallest encoded size of one element of each list [bytes], used to reject counts
// that cannot fit in the rest of the file before allocating anything.
constexpr uint64_t kMinCameraBytes = 4 + 4 + 4 + 4 + 4 * 8 + 4;
constexpr uint64_t kMinKeyframeBytes = 8 + 8 + 4 + 7 * 8 + 4 + 4 + 8 + 8;
constexpr uint64_t kKeypointBytes = 4 + 4 + 4 + 4 + 8;
constexpr uint64_t kMinPointBytes = 8 + 3 * 8 + 3 + 32 + 8 + 8;
constexpr uint64_t kObservationBytes = 8 + 4;
constexpr uint64_t kLineBytes = 8 + 6 * 8;
constexpr uint64_t kMinMetadataBytes = 4 + 4;
constexpr uint64_t kHeaderBytes = 8 + 4 + 4 + 5 * 8;
constexpr uint64_t kFooterBytes = 4;

void PutVector3(ByteWriter& w, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) w.Put<double>(v[i]);
}

Eigen::Vector3d GetVector3(ByteReader& r, const char* what) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = r.GetFinite(what);
  return v;
}

}  // namespace

void WriteMap(const Map& map, const std::filesystem::path& path) {
  ByteWriter w;
  w.PutBytes(kMagic, sizeof(kMagic));
  w.Put<uint32_t>(kMapFileVersion);
  w.Put<uint32_t>(0);  // flags, reserved
  w.Put<uint64_t>(map.cameras.size());
  w.Put<uint64_t>(map.keyframes.size());
  w.Put<uint64_t>(map.points.size());
  w.Put<uint64_t>(map.lines.size());
  w.Put<uint64_t>(map.metadata.size());
  for (const MapCamera& c : map.cameras) {
    w.Put<int32_t>(c.id);
    w.PutString(c.model);
    w.Put<int32_t>(c.width);
    w.Put<int32_t>(c.height);
    w.Put<double>(c.fx);
    w.Put<double>(c.fy);
    w.Put<double>(c.cx);
    w.Put<double>(c.cy);
    w.Put<uint32_t>(static_cast<uint32_t>(c.distortion.size()));
    for (double d : c.distortion) w.Put<double>(d);
  }
  for (const MapKeyframe& k : map.keyframes) {
    w.Put<int64_t>(k.id);
    w.Put<int64_t>(k.t_ns);
    w.Put<int32_t>(k.camera_id);
    const Eigen::Quaterniond& q = k.T_world_cam.quaternion();
    w.Put<double>(q.w());
    w.Put<double>(q.x());
    w.Put<double>(q.y());
    w.Put<double>(q.z());
    PutVector3(w, k.T_world_cam.translation());
    w.PutString(k.image_path);
    w.PutString(k.depth_path);
    w.Put<double>(k.depth_scale);
    w.Put<uint64_t>(k.keypoints.size());
    for (const MapKeypoint& kp : k.keypoints) {
      w.Put<float>(kp.u);
      w.Put<float>(kp.v);
      w.Put<float>(kp.depth_m);
      w.Put<int32_t>(kp.octave);
      w.Put<int64_t>(kp.point_id);
    }
    w.Put<uint8_t>(k.descriptors.empty() ? 0 : 1);
    for (const auto& d : k.descriptors) w.PutBytes(d.data(), d.size());
    w.Put<int64_t>(k.constraint_reference);
    if (k.constraint_reference >= 0) {
      const Eigen::Quaterniond& cq = k.reference_from_this.quaternion();
      for (double x : {cq.w(), cq.x(), cq.y(), cq.z()}) w.Put<double>(x);
      PutVector3(w, k.reference_from_this.translation());
      for (int i = 0; i < 6; ++i)
        for (int j = i; j < 6; ++j) w.Put<double>(k.constraint_information(i, j));
    }
  }
  for (const MapPoint& p : map.points) {
    w.Put<int64_t>(p.id);
    PutVector3(w, p.position);
    w.PutBytes(p.rgb.data(), 3);
    w.PutBytes(p.descriptor.data(), 32);
    w.Put<double>(p.error_px);
    w.Put<uint64_t>(p.observations.size());
    for (const MapObservation& o : p.observations) {
      w.Put<int64_t>(o.keyframe_id);
      w.Put<int32_t>(o.keypoint_index);
    }
  }
  for (const MapLine& l : map.lines) {
    w.Put<int64_t>(l.id);
    PutVector3(w, l.start);
    PutVector3(w, l.end);
  }
  for (const auto& [key, value] : map.metadata) {
    w.PutString(key);
    w.PutString(value);
  }
  w.Put<uint32_t>(Crc32(w.buffer().data(), w.buffer().size()));

  AtomicFileWriter out(path, /*binary=*/true);
  out.stream().write(w.buffer().data(), static_cast<std::streamsize>(w.buffer().size()));
  out.Commit();
}

Map ReadMap(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string data = ReadBinaryFile(path, "map");
  // The whole file minus the checksum is parsed; the checksum is checked last, so a
  // truncation is reported where the data ends rather than as a checksum mismatch.
  CheckMagic(file, data, kMagic, "map", "IMMAP");
  const size_t body_end = data.size() >= kFooterBytes ? data.size() - kFooterBytes : 0;
  ByteReader r(file, data, body_end);
  char magic[8];
  r.GetBytes(magic, 8, "magic");
  const uint64_t version_at = r.offset();
  const uint32_t version = r.Get<uint32_t>("version");
  if (version == 0 || version > kMapFileVersion)
    r.Fail(version_at, "unsupported map file version " + std::to_string(version) +
                           " (this build reads version 1 to " + std::to_string(kMapFileVersion) +
                           ")");
  const uint64_t flags_at = r.offset();
  if (r.Get<uint32_t>("flags") != 0) r.Fail(flags_at, "unknown flags set (file corrupt)");
  if (data.size() < kHeaderBytes + kFooterBytes)
    r.Fail(r.offset(), "file truncated: the header needs " +
                           std::to_string(kHeaderBytes + kFooterBytes) + " bytes, the file has " +
                           std::to_string(data.size()));

  uint64_t count_at[5];
  uint64_t counts[5];
  for (int i = 0; i < 5; ++i) {
    count_at[i] = r.offset();
    counts[i] = r.Get<uint64_t>("count");
  }
  const char* names[5] = {"cameras", "keyframes", "points", "lines", "metadata entries"};
  const uint64_t min_bytes[5] = {kMinCameraBytes, kMinKeyframeBytes, kMinPointBytes, kLineBytes,
                                 kMinMetadataBytes};
  // Together the lists must fit in the file.
  {
    uint64_t needed = 0;
    for (int i = 0; i < 5; ++i) {
      r.CheckCount(count_at[i], counts[i], min_bytes[i], names[i]);
      needed += counts[i] * min_bytes[i];
      if (needed > r.remaining())
        r.Fail(count_at[i], std::string("bad count: ") + std::to_string(counts[i]) + " " +
                                names[i] + " do not fit with the lists before them in the " +
                                std::to_string(r.remaining()) +
                                " bytes left (file truncated or corrupt)");
    }
  }

  Map map;
  map.cameras.resize(counts[0]);
  for (MapCamera& c : map.cameras) {
    c.id = r.Get<int32_t>("camera id");
    c.model = r.GetString("camera model");
    const uint64_t size_at = r.offset();
    c.width = r.Get<int32_t>("camera width");
    c.height = r.Get<int32_t>("camera height");
    if (c.width < 0 || c.height < 0)
      r.Fail(size_at, "negative camera size " + std::to_string(c.width) + "x" +
                          std::to_string(c.height) + " (file corrupt)");
    c.fx = r.GetFinite("fx");
    c.fy = r.GetFinite("fy");
    c.cx = r.GetFinite("cx");
    c.cy = r.GetFinite("cy");
    const uint64_t n_at = r.offset();
    const uint32_t n = r.Get<uint32_t>("distortion count");
    r.CheckCount(n_at, n, 8, "distortion coefficients");
    c.distortion.resize(n);
    for (double& d : c.distortion) d = r.GetFinite("distortion coefficient");
  }
  map.keyframes.resize(counts[1]);
  for (MapKeyframe& k : map.keyframes) {
    k.id = r.Get<int64_t>("keyframe id");
    k.t_ns = r.Get<int64_t>("keyframe time");
    k.camera_id = r.Get<int32_t>("keyframe camera id");
    const uint64_t q_at = r.offset();
    const double qw = r.GetFinite("quaternion"), qx = r.GetFinite("quaternion"),
                 qy = r.GetFinite("quaternion"), qz = r.GetFinite("quaternion");
    const Eigen::Quaterniond q(qw, qx, qy, qz);
    if (std::abs(q.norm() - 1.0) > 1e-6)
      r.Fail(q_at, "keyframe " + std::to_string(k.id) + " has a non-unit quaternion (norm " +
                       std::to_string(q.norm()) + "; file corrupt)");
    const Eigen::Vector3d t = GetVector3(r, "translation");
    k.T_world_cam = SE3(q, t);
    k.image_path = r.GetString("image path");
    k.depth_path = r.GetString("depth path");
    k.depth_scale = r.GetFinite("depth scale");
    const uint64_t n = r.GetCount("keypoints", kKeypointBytes);
    k.keypoints.resize(n);
    for (MapKeypoint& kp : k.keypoints) {
      kp.u = r.Get<float>("keypoint u");
      kp.v = r.Get<float>("keypoint v");
      kp.depth_m = r.Get<float>("keypoint depth");
      kp.octave = r.Get<int32_t>("keypoint octave");
      kp.point_id = r.Get<int64_t>("keypoint point id");
    }
    if (version >= 2) {
      const uint64_t flag_at = r.offset();
      const uint8_t has = r.Get<uint8_t>("keyframe descriptor flag");
      if (has > 1) r.Fail(flag_at, "keyframe descriptor flag " + std::to_string(has) + " is not 0 or 1 (file corrupt)");
      if (has) {
        r.CheckCount(flag_at, n, 32, "keypoint descriptors");
        k.descriptors.resize(n);
        for (auto& d : k.descriptors) r.GetBytes(d.data(), 32, "keypoint descriptor");
      }
      k.constraint_reference = r.Get<int64_t>("keyframe constraint reference");
      if (k.constraint_reference >= 0) {
        const uint64_t cq_at = r.offset();
        const double w = r.GetFinite("constraint quaternion"), x = r.GetFinite("constraint quaternion"),
                     y = r.GetFinite("constraint quaternion"), z = r.GetFinite("constraint quaternion");
        const Eigen::Quaterniond cq(w, x, y, z);
        if (std::abs(cq.norm() - 1.0) > 1e-6)
          r.Fail(cq_at, "keyframe " + std::to_string(k.id) + " constraint has a non-unit quaternion (file corrupt)");
        k.reference_from_this = SE3(cq, GetVector3(r, "constraint translation"));
        for (int i = 0; i < 6; ++i)
          for (int j = i; j < 6; ++j)
            k.constraint_information(i, j) = k.constraint_information(j, i) = r.GetFinite("constraint information");
      }
    }
  }
  map.points.resize(counts[2]);
  for (MapPoint& p : map.points) {
    p.id = r.Get<int64_t>("point id");
    p.position = GetVector3(r, "point position");
    r.GetBytes(p.rgb.data(), 3, "point colour");
    r.GetBytes(p.descriptor.data(), 32, "point descriptor");
    p.error_px = r.GetFinite("point error");
    const uint64_t n = r.GetCount("observations", kObservationBytes);
    p.observations.resize(n);
    for (MapObservation& o : p.observations) {
      o.keyframe_id = r.Get<int64_t>("observation keyframe id");
      o.keypoint_index = r.Get<int32_t>("observation keypoint index");
    }
  }
  map.lines.resize(counts[3]);
  for (MapLine& l : map.lines) {
    l.id = r.Get<int64_t>("line id");
    l.start = GetVector3(r, "line start");
    l.end = GetVector3(r, "line end");
  }
  for (uint64_t i = 0; i < counts[4]; ++i) {
    const uint64_t at = r.offset();
    std::string key = r.GetString("metadata key");
    std::string value = r.GetString("metadata value");
    if (!map.metadata.emplace(std::move(key), std::move(value)).second)
      r.Fail(at, "metadata key repeats (file corrupt)");
  }
  if (r.remaining() > 0)
    r.Fail(r.offset(),
           std::to_string(r.remaining()) + " unexpected bytes after the last list (file corrupt)");
  CheckCrcFooter(r, data, body_end);

  try {
    map.Validate();
  } catch (const RuntimeError& e) {
    throw InputError(file, 0, e.what());
  }
  return map;
}

}  // namespace inspectmap
