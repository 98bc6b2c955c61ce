#include "export/colmap.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {
namespace {

struct ColmapCamera {
  uint32_t id = 0;
  int model_id = 1;
  const char* model = "PINHOLE";
  uint64_t width = 0, height = 0;
  std::vector<double> params;
};

bool AllZero(const std::vector<double>& v) {
  for (double x : v)
    if (x != 0) return false;
  return true;
}

ColmapCamera ToColmapCamera(const MapCamera& c, uint32_t id) {
  ColmapCamera out;
  out.id = id;
  out.width = static_cast<uint64_t>(c.width);
  out.height = static_cast<uint64_t>(c.height);
  // COLMAP: centre of the top-left pixel at (0.5, 0.5); OpenCV / ours: (0, 0).
  out.params = {c.fx, c.fy, c.cx + 0.5, c.cy + 0.5};
  const std::vector<double>& d = c.distortion;
  if (c.model == "pinhole" || AllZero(d)) {
    out.model_id = 1;
    out.model = "PINHOLE";
  } else if (c.model == "radtan" && d.size() == 4) {
    out.model_id = 4;
    out.model = "OPENCV";
    out.params.insert(out.params.end(), d.begin(), d.end());
  } else if (c.model == "radtan" && d.size() == 5) {
    out.model_id = 6;
    out.model = "FULL_OPENCV";  // fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6
    out.params.insert(out.params.end(), d.begin(), d.end());
    out.params.insert(out.params.end(), {0.0, 0.0, 0.0});
  } else if (c.model == "equidistant" && d.size() == 4) {
    out.model_id = 5;
    out.model = "OPENCV_FISHEYE";
    out.params.insert(out.params.end(), d.begin(), d.end());
  } else {
    throw InputError("map camera " + std::to_string(c.id) + ": model '" + c.model + "' with " +
                     std::to_string(d.size()) + " distortion coefficients has no COLMAP model");
  }
  return out;
}

// The model in COLMAP's terms, built once for both encodings.
struct Model {
  std::vector<ColmapCamera> cameras;
  struct Image {
    uint32_t id = 0;
    uint32_t camera_id = 0;
    Eigen::Quaterniond q;  // camera_from_world, w >= 0
    Eigen::Vector3d t;
    std::string name;
    std::vector<Eigen::Vector2d> xy;  // COLMAP pixel convention
    std::vector<uint64_t> point3d;    // kInvalid = none
  };
  std::vector<Image> images;
  struct Point {
    uint64_t id = 0;
    Eigen::Vector3d xyz;
    std::array<uint8_t, 3> rgb;
    double error = 0;
    std::vector<std::pair<uint32_t, uint32_t>> track;  // (image id, point2D idx)
  };
  std::vector<Point> points;
  int64_t observations = 0;
};

constexpr uint64_t kInvalidPoint3D = std::numeric_limits<uint64_t>::max();

Model BuildModel(const Map& map, const ColmapOptions& options, bool with_names) {
  Model m;
  std::unordered_map<int, uint32_t> camera_index;
  for (size_t i = 0; i < map.cameras.size(); ++i) {
    m.cameras.push_back(ToColmapCamera(map.cameras[i], static_cast<uint32_t>(i + 1)));
    camera_index[map.cameras[i].id] = static_cast<uint32_t>(i + 1);
  }
  std::unordered_map<int64_t, size_t> image_index;
  for (size_t i = 0; i < map.keyframes.size(); ++i) {
    const MapKeyframe& k = map.keyframes[i];
    Model::Image im;
    im.id = static_cast<uint32_t>(i + 1);
    const auto cam = camera_index.find(k.camera_id);
    if (cam == camera_index.end())
      throw InputError("keyframe " + std::to_string(k.id) + " names a missing camera");
    im.camera_id = cam->second;
    const SE3 cam_from_world = k.T_world_cam.inverse();
    im.q = cam_from_world.quaternion();
    if (im.q.w() < 0) im.q.coeffs() *= -1;
    im.t = cam_from_world.translation();
    if (with_names) {
      im.name = k.image_path.empty() ? "keyframe_" + std::to_string(k.id) + ".png" : k.image_path;
      for (char c : im.name)
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\0')
          throw InputError(k.image_path, 0,
                           "COLMAP image names cannot contain spaces or control characters");
    }
    im.xy.reserve(k.keypoints.size());
    for (const MapKeypoint& kp : k.keypoints) im.xy.emplace_back(kp.u + 0.5, kp.v + 0.5);
    im.point3d.assign(k.keypoints.size(), kInvalidPoint3D);
    image_index[k.id] = i;
    m.images.push_back(std::move(im));
  }
  for (const MapPoint& p : map.points) {
    if (static_cast<int64_t>(p.observations.size()) < options.min_track_length) continue;
    Model::Point q;
    q.id = m.points.size() + 1;
    q.xyz = p.position;
    q.rgb = p.rgb;
    q.error = p.error_px;
    for (const MapObservation& o : p.observations) {
      const auto it = image_index.find(o.keyframe_id);
      if (it == image_index.end() || o.keypoint_index < 0 ||
          static_cast<size_t>(o.keypoint_index) >= m.images[it->second].point3d.size())
        throw InputError("map point " + std::to_string(p.id) +
                         " has an observation of a missing keyframe or keypoint");
      Model::Image& im = m.images[it->second];
      im.point3d[o.keypoint_index] = q.id;
      q.track.emplace_back(im.id, static_cast<uint32_t>(o.keypoint_index));
    }
    m.observations += static_cast<int64_t>(q.track.size());
    m.points.push_back(std::move(q));
  }
  return m;
}

ColmapSummary Summarise(const Model& m) {
  ColmapSummary s;
  s.cameras = static_cast<int64_t>(m.cameras.size());
  s.images = static_cast<int64_t>(m.images.size());
  s.points = static_cast<int64_t>(m.points.size());
  s.observations = m.observations;
  s.mean_track_length = s.points ? double(s.observations) / double(s.points) : 0.0;
  s.mean_observations_per_image = s.images ? double(s.observations) / double(s.images) : 0.0;
  double sum = 0;
  for (const auto& p : m.points) sum += p.error;
  s.mean_reprojection_error = s.points ? sum / double(s.points) : 0.0;
  return s;
}

std::ofstream Open(const std::filesystem::path& path, bool binary) {
  std::ofstream f(path, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
  if (!f) throw RuntimeError("cannot write " + path.string());
  return f;
}
void Close(std::ofstream& f, const std::filesystem::path& path) {
  f.flush();
  if (!f) throw RuntimeError("error while writing " + path.string());
  f.close();
}

void WriteText(const Model& m, const ColmapSummary& s, const std::filesystem::path& dir) {
  {
    const auto path = dir / "cameras.txt";
    std::ofstream f = Open(path, false);
    f.precision(17);
    f << "# Camera list with one line of data per camera:\n"
         "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      << "# Number of cameras: " << m.cameras.size() << "\n";
    for (const ColmapCamera& c : m.cameras) {
      f << c.id << ' ' << c.model << ' ' << c.width << ' ' << c.height;
      for (double p : c.params) f << ' ' << p;
      f << '\n';
    }
    Close(f, path);
  }
  {
    const auto path = dir / "images.txt";
    std::ofstream f = Open(path, false);
    f.precision(17);
    f << "# Image list with two lines of data per image:\n"
         "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
         "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      << "# Number of images: " << m.images.size()
      << ", mean observations per image: " << s.mean_observations_per_image << "\n";
    for (const Model::Image& im : m.images) {
      f << im.id << ' ' << im.q.w() << ' ' << im.q.x() << ' ' << im.q.y() << ' ' << im.q.z() << ' '
        << im.t.x() << ' ' << im.t.y() << ' ' << im.t.z() << ' ' << im.camera_id << ' ' << im.name
        << '\n';
      for (size_t j = 0; j < im.xy.size(); ++j) {
        if (j) f << ' ';
        f << im.xy[j].x() << ' ' << im.xy[j].y() << ' ';
        if (im.point3d[j] == kInvalidPoint3D)
          f << -1;
        else
          f << im.point3d[j];
      }
      f << '\n';
    }
    Close(f, path);
  }
  {
    const auto path = dir / "points3D.txt";
    std::ofstream f = Open(path, false);
    f.precision(17);
    f << "# 3D point list with one line of data per point:\n"
         "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      << "# Number of points: " << m.points.size() << ", mean track length: " << s.mean_track_length
      << "\n";
    for (const Model::Point& p : m.points) {
      f << p.id << ' ' << p.xyz.x() << ' ' << p.xyz.y() << ' ' << p.xyz.z() << ' ' << int(p.rgb[0])
        << ' ' << int(p.rgb[1]) << ' ' << int(p.rgb[2]) << ' ' << p.error;
      for (const auto& [image, idx] : p.track) f << ' ' << image << ' ' << idx;
      f << '\n';
    }
    Close(f, path);
  }
}

// Little-endian binary encoder (COLMAP's WriteBinaryLittleEndian).
class Bin {
 public:
  template <typename T>
  void Put(T value) {
    static_assert(std::is_arithmetic_v<T>);
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    // Host is little endian on every platform Debian builds this project for; make it
    // explicit anyway.
    if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
    buf_.append(bytes, sizeof(T));
  }
  void PutCString(const std::string& s) {
    buf_.append(s);
    buf_.push_back('\0');
  }
  void Save(const std::filesystem::path& path) const {
    std::ofstream f = Open(path, true);
    f.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
    Close(f, path);
  }

 private:
  std::string buf_;
};

void WriteBinary(const Model& m, const std::filesystem::path& dir) {
  {
    Bin b;
    b.Put<uint64_t>(m.cameras.size());
    for (const ColmapCamera& c : m.cameras) {
      b.Put<uint32_t>(c.id);  // camera_t
      b.Put<int32_t>(c.model_id);
      b.Put<uint64_t>(c.width);
      b.Put<uint64_t>(c.height);
      for (double p : c.params) b.Put<double>(p);
    }
    b.Save(dir / "cameras.bin");
  }
  {
    Bin b;
    b.Put<uint64_t>(m.images.size());
    for (const Model::Image& im : m.images) {
      b.Put<uint32_t>(im.id);  // image_t
      b.Put<double>(im.q.w());
      b.Put<double>(im.q.x());
      b.Put<double>(im.q.y());
      b.Put<double>(im.q.z());
      b.Put<double>(im.t.x());
      b.Put<double>(im.t.y());
      b.Put<double>(im.t.z());
      b.Put<uint32_t>(im.camera_id);
      b.PutCString(im.name);
      b.Put<uint64_t>(im.xy.size());
      for (size_t j = 0; j < im.xy.size(); ++j) {
        b.Put<double>(im.xy[j].x());
        b.Put<double>(im.xy[j].y());
        b.Put<uint64_t>(im.point3d[j]);  // point3D_t, max = invalid
      }
    }
    b.Save(dir / "images.bin");
  }
  {
    Bin b;
    b.Put<uint64_t>(m.points.size());
    for (const Model::Point& p : m.points) {
      b.Put<uint64_t>(p.id);
      b.Put<double>(p.xyz.x());
      b.Put<double>(p.xyz.y());
      b.Put<double>(p.xyz.z());
      b.Put<uint8_t>(p.rgb[0]);
      b.Put<uint8_t>(p.rgb[1]);
      b.Put<uint8_t>(p.rgb[2]);
      b.Put<double>(p.error);
      b.Put<uint64_t>(p.track.size());
      for (const auto& [image, idx] : p.track) {
        b.Put<uint32_t>(image);  // image_t
        b.Put<uint32_t>(idx);    // point2D_t
      }
    }
    b.Save(dir / "points3D.bin");
  }
}

}  // namespace

ColmapSummary SummariseColmapModel(const Map& map, const ColmapOptions& options) {
  return Summarise(BuildModel(map, options, /*with_names=*/false));
}

ColmapSummary WriteColmapModel(const Map& map, const std::filesystem::path& dir, bool binary,
                               const ColmapOptions& options) {
  const Model model = BuildModel(map, options, /*with_names=*/true);
  const ColmapSummary summary = Summarise(model);
  AtomicOutputDir out(dir, /*replace=*/true);
  if (binary)
    WriteBinary(model, out.temp_path());
  else
    WriteText(model, summary, out.temp_path());
  out.Commit();
  return summary;
}

}  // namespace inspectmap
