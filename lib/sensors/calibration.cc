#include "sensors/calibration.h"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <set>
#include <sstream>

#include "util/text_file.h"

namespace inspectmap {
namespace {

// Loads a YAML file, turning an OpenCV "%YAML:1.0" directive (rejected by yaml-cpp)
// into a comment so that line numbers stay right.
YAML::Node LoadYaml(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(file, 0, "file does not exist");
  std::ifstream in(path);
  if (!in) throw InputError(file, 0, "cannot open file for reading");
  std::ostringstream text;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("%YAML:", 0) == 0) line = "#" + line;
    text << line << "\n";
  }
  try {
    return YAML::Load(text.str());
  } catch (const YAML::ParserException& e) {
    throw InputError(file, e.mark.line + 1, "invalid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(file, 0, std::string("cannot read YAML: ") + e.what());
  }
}

int64_t LineOf(const YAML::Node& node) {
  return node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
}

// A YAML mapping being read: typed accessors that record the keys used and fail
// with the file, line and dotted key path.
class MapReader {
 public:
  MapReader(std::string file, YAML::Node node, std::string path)
      : file_(std::move(file)), node_(std::move(node)), path_(std::move(path)) {
    if (!node_.IsMap())
      Fail(node_, (path_.empty() ? std::string("document") : "'" + path_ + "'") +
                      " must be a mapping");
  }

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& message) const {
    throw InputError(file_, LineOf(node), message);
  }
  std::string Key(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& file() const { return file_; }
  const YAML::Node& node() const { return node_; }

  // The value of `key` (marked used), or an invalid node if absent / null.
  YAML::Node Find(const std::string& key) {
    YAML::Node value = node_[key];
    if (!value) return value;
    used_.insert(key);
    return value.IsNull() ? YAML::Node(YAML::NodeType::Undefined) : value;
  }
  YAML::Node Require(const std::string& key) {
    YAML::Node value = Find(key);
    if (!value) Fail(node_, "missing key '" + Key(key) + "'");
    return value;
  }

  double Number(const YAML::Node& value, const std::string& key) const {
    double out = 0;
    if (!value.IsScalar() || !YAML::convert<double>::decode(value, out))
      Fail(value, "key '" + key + "' must be a number, got '" + Text(value) + "'");
    if (!std::isfinite(out)) Fail(value, "key '" + key + "' must be finite, got '" + Text(value) + "'");
    return out;
  }
  bool Opt(const std::string& key, double* out) {
    YAML::Node v = Find(key);
    if (v) *out = Number(v, Key(key));
    return bool(v);
  }
  double ReqDouble(const std::string& key) { return Number(Require(key), Key(key)); }
  bool Opt(const std::string& key, int* out) {
    YAML::Node v = Find(key);
    if (!v) return false;
    if (!v.IsScalar() || !YAML::convert<int>::decode(v, *out))
      Fail(v, "key '" + Key(key) + "' must be an integer, got '" + Text(v) + "'");
    return true;
  }
  int ReqInt(const std::string& key) {
    int out = 0;
    if (!Opt(key, &out)) Fail(node_, "missing key '" + Key(key) + "'");
    return out;
  }
  bool Opt(const std::string& key, bool* out) {
    YAML::Node v = Find(key);
    if (!v) return false;
    if (!v.IsScalar() || !YAML::convert<bool>::decode(v, *out))
      Fail(v, "key '" + Key(key) + "' must be true or false, got '" + Text(v) + "'");
    return true;
  }
  bool Opt(const std::string& key, std::string* out) {
    YAML::Node v = Find(key);
    if (!v) return false;
    if (!v.IsScalar()) Fail(v, "key '" + Key(key) + "' must be a string");
    *out = v.Scalar();
    return true;
  }
  std::string ReqString(const std::string& key) {
    std::string out;
    if (!Opt(key, &out)) Fail(node_, "missing key '" + Key(key) + "'");
    return out;
  }
  // A flat list of numbers (nested lists are flattened); `size` < 0 = any length.
  std::vector<double> List(const YAML::Node& value, const std::string& key, int size) const {
    if (!value.IsSequence()) Fail(value, "key '" + key + "' must be a list of numbers");
    std::vector<double> out;
    for (const auto& item : value) {
      if (item.IsSequence()) {
        for (double x : List(item, key, -1)) out.push_back(x);
      } else {
        out.push_back(Number(item, key));
      }
    }
    if (size >= 0 && static_cast<int>(out.size()) != size)
      Fail(value, "key '" + key + "' must hold " + std::to_string(size) + " numbers, got " +
                      std::to_string(out.size()));
    return out;
  }
  bool Opt(const std::string& key, std::vector<double>* out, int size = -1) {
    YAML::Node v = Find(key);
    if (v) *out = List(v, Key(key), size);
    return bool(v);
  }
  std::vector<double> ReqList(const std::string& key, int size) {
    return List(Require(key), Key(key), size);
  }

  // Throws for the first key no accessor asked for.
  void Finish() const {
    for (const auto& kv : node_) {
      const std::string k = kv.first.Scalar();
      if (!used_.count(k)) Fail(kv.first, "unknown key '" + Key(k) + "'");
    }
  }

 private:
  static std::string Text(const YAML::Node& v) { return v.IsScalar() ? v.Scalar() : "<non-scalar>"; }

  std::string file_;
  YAML::Node node_;
  std::string path_;
  std::set<std::string> used_;
};

// OptionVisitor over a MapReader, so Options structs read inline fields.
class MapVisitor : public OptionVisitor {
 public:
  explicit MapVisitor(MapReader* m) : m_(m) {}
  void Field(const char* key, bool* value, const char*) override { m_->Opt(key, value); }
  void Field(const char* key, int* value, const char*) override { m_->Opt(key, value); }
  void Field(const char* key, int64_t* value, const char*) override {
    int v = static_cast<int>(*value);
    if (m_->Opt(key, &v)) *value = v;
  }
  void Field(const char* key, double* value, const char*) override { m_->Opt(key, value); }
  void Field(const char* key, std::string* value, const char*) override { m_->Opt(key, value); }
  void Field(const char* key, std::vector<double>* value, const char*) override {
    m_->Opt(key, value);
  }

 protected:
  bool BeginSection(const char*) override { return false; }
  void EndSection() override {}

 private:
  MapReader* m_;
};

SE3 TransformFromMatrix(const MapReader& m, const YAML::Node& at, const std::string& key,
                        const std::vector<double>& v) {
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) T(i / 4, i % 4) = v[i];
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6)
    m.Fail(at, "key '" + key + "': last row of the 4x4 transform must be 0 0 0 1");
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-5 ||
      R.determinant() < 0)
    m.Fail(at, "key '" + key + "': rotation part is not a rotation matrix");
  return SE3(T);
}

// A transform: 16 numbers (4x4 row-major), {quaternion_wxyz, translation}, or the
// EuRoC/OpenCV matrix form {rows: 4, cols: 4, data: [16 numbers]}. Absent = identity.
SE3 ReadTransform(MapReader& parent, const std::string& key, bool required) {
  YAML::Node node = required ? parent.Require(key) : parent.Find(key);
  const std::string path = parent.Key(key);
  if (!node) return SE3();
  if (node.IsSequence()) return TransformFromMatrix(parent, node, path, parent.List(node, path, 16));
  MapReader m(parent.file(), node, path);
  SE3 out;
  if (m.node()["data"]) {
    int rows = 4, cols = 4;
    m.Opt("rows", &rows);
    m.Opt("cols", &cols);
    if (rows != 4 || cols != 4) m.Fail(node, "key '" + path + "' must be a 4x4 matrix");
    out = TransformFromMatrix(m, node, path, m.ReqList("data", 16));
    m.Find("dt");  // OpenCV matrix element type, e.g. "d".
  } else {
    const std::vector<double> q = m.ReqList("quaternion_wxyz", 4);
    const std::vector<double> t = m.ReqList("translation", 3);
    const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    if (std::abs(quat.norm() - 1.0) > 1e-3)
      m.Fail(node, "key '" + path + ".quaternion_wxyz' must be a unit quaternion");
    out = SE3(quat, Eigen::Vector3d(t[0], t[1], t[2]));
  }
  m.Finish();
  return out;
}

// Runs `check` and re-throws its InputError with the file and line of `at`.
template <typename F>
void WithLocation(const std::string& file, const YAML::Node& at, const std::string& prefix,
                  F check) {
  try {
    check();
  } catch (const InputError& e) {
    if (!e.file().empty()) throw;
    throw InputError(file, LineOf(at), prefix + e.message());
  }
}

std::string Num(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}
std::string NumList(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + "]";
}
std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
std::string TransformYaml(const SE3& T) {
  const Eigen::Quaterniond& q = T.quaternion();
  const Eigen::Vector3d& t = T.translation();
  return "{quaternion_wxyz: " + NumList({q.w(), q.x(), q.y(), q.z()}) +
         ", translation: " + NumList({t.x(), t.y(), t.z()}) + "}";
}
std::string TransformSummary(const SE3& T) {
  std::ostringstream s;
  s.precision(4);
  s << "t=[" << T.translation().x() << ", " << T.translation().y() << ", "
    << T.translation().z() << "] m, angle=" << T.rotation().angle() * 180.0 / std::numbers::pi << " deg";
  return s.str();
}

std::string NameFromPath(const std::filesystem::path& path, const std::string& fallback) {
  const std::string dir = std::filesystem::absolute(path).parent_path().filename().string();
  return dir.empty() ? fallback : dir;
}

void CheckSensorType(MapReader& m, const std::string& expected) {
  std::string type;
  if (m.Opt("sensor_type", &type) && type != expected)
    m.Fail(m.node()["sensor_type"],
           "key 'sensor_type' is '" + type + "', expected '" + expected + "'");
}

}  // namespace

void ImuNoise::Visit(OptionVisitor& v) {
  v.Field("gyro_noise_density", &gyro_noise_density, "gyro white noise [rad/s/sqrt(Hz)]");
  v.Field("gyro_random_walk", &gyro_random_walk, "gyro bias random walk [rad/s^2/sqrt(Hz)]");
  v.Field("accel_noise_density", &accel_noise_density, "accel white noise [m/s^2/sqrt(Hz)]");
  v.Field("accel_random_walk", &accel_random_walk, "accel bias random walk [m/s^3/sqrt(Hz)]");
}

void ImuNoise::Check() const {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  CheckOption(positive(gyro_noise_density), "gyro_noise_density", "must be finite and > 0");
  CheckOption(positive(gyro_random_walk), "gyro_random_walk", "must be finite and > 0");
  CheckOption(positive(accel_noise_density), "accel_noise_density", "must be finite and > 0");
  CheckOption(positive(accel_random_walk), "accel_random_walk", "must be finite and > 0");
}

void WheelCalibration::Check() const {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  CheckOption(positive(radius_left_m), "radius_left_m", "must be finite and > 0");
  CheckOption(positive(radius_right_m), "radius_right_m", "must be finite and > 0");
  CheckOption(positive(baseline_m), "baseline_m", "must be finite and > 0");
  CheckOption(ticks_per_revolution >= 0, "ticks_per_revolution", "must be >= 0");
  CheckOption(positive(speed_noise_density), "speed_noise_density", "must be finite and > 0");
  CheckOption(positive(rate_hz), "rate_hz", "must be finite and > 0");
}

std::string SensorRig::Summary() const {
  std::ostringstream s;
  for (const auto& c : cameras) {
    s << "camera " << c.name << ": " << (c.camera ? c.camera->Summary() : "(none)");
    if (c.rate_hz > 0) s << ", " << c.rate_hz << " Hz";
    s << ", body_from_camera " << TransformSummary(c.body_from_camera) << "\n";
  }
  if (imu) {
    s << "imu " << imu->name << ": " << imu->rate_hz << " Hz, gyro noise "
      << imu->noise.gyro_noise_density << " rad/s/sqrt(Hz) walk " << imu->noise.gyro_random_walk
      << ", accel noise " << imu->noise.accel_noise_density << " m/s^2/sqrt(Hz) walk "
      << imu->noise.accel_random_walk << ", body_from_imu " << TransformSummary(imu->body_from_imu)
      << "\n";
  }
  if (wheel) {
    s << "wheel: radius L " << wheel->radius_left_m << " m R " << wheel->radius_right_m
      << " m, baseline " << wheel->baseline_m << " m, "
      << (wheel->ticks_per_revolution > 0
              ? std::to_string(wheel->ticks_per_revolution) + " ticks/rev"
              : std::string("angular speed input"))
      << ", " << wheel->rate_hz << " Hz, body_from_wheel " << TransformSummary(wheel->body_from_wheel)
      << "\n";
  }
  if (depth) {
    s << "depth: factor " << depth->depth_factor << " units/m, max " << depth->max_depth_m
      << " m\n";
  }
  const std::string out = s.str();
  return out.empty() ? "(empty rig)\n" : out;
}

namespace {

std::string YamlNum(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}
std::string YamlList(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + YamlNum(v[i]);
  return s + "]";
}
std::string TbsYaml(const SE3& T) {
  std::vector<double> d;
  const Eigen::Matrix4d m = T.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) d.push_back(m(r, c));
  return "T_BS:\n  cols: 4\n  rows: 4\n  data: " + YamlList(d) + "\n";
}
std::string Head(const char* type, const std::string& comment) {
  std::string s = std::string("sensor_type: ") + type + "\n";
  if (!comment.empty()) s += "comment: \"" + comment + "\"\n";
  return s;
}

}  // namespace

std::string EurocCameraYaml(const CameraCalibration& c, const std::string& comment) {
  const CameraModel& m = *c.camera;
  const std::string dist = m.type() == CameraModelType::kRadTan        ? "radial-tangential"
                           : m.type() == CameraModelType::kEquidistant ? "equidistant"
                                                                       : "none";
  return Head("camera", comment) + TbsYaml(c.body_from_camera) + "rate_hz: " + YamlNum(c.rate_hz) +
         "\nresolution: [" + std::to_string(m.width()) + ", " + std::to_string(m.height()) +
         "]\ncamera_model: pinhole\nintrinsics: " + YamlList({m.fx(), m.fy(), m.cx(), m.cy()}) +
         "\ndistortion_model: " + dist + "\ndistortion_coefficients: " + YamlList(m.distortion()) +
         "\n";
}

std::string EurocImuYaml(const ImuCalibration& c, const std::string& comment) {
  const ImuNoise& n = c.noise;
  return Head("imu", comment) + TbsYaml(c.body_from_imu) + "rate_hz: " + YamlNum(c.rate_hz) +
         "\ngyroscope_noise_density: " + YamlNum(n.gyro_noise_density) +
         "\ngyroscope_random_walk: " + YamlNum(n.gyro_random_walk) +
         "\naccelerometer_noise_density: " + YamlNum(n.accel_noise_density) +
         "\naccelerometer_random_walk: " + YamlNum(n.accel_random_walk) + "\n";
}

std::string WheelSensorYaml(const WheelCalibration& w, const std::string& comment) {
  return Head("wheel", comment) + TbsYaml(w.body_from_wheel) + "rate_hz: " + YamlNum(w.rate_hz) +
         "\nradius_left_m: " + YamlNum(w.radius_left_m) + "\nradius_right_m: " +
         YamlNum(w.radius_right_m) + "\nbaseline_m: " + YamlNum(w.baseline_m) +
         "\nticks_per_revolution: " + std::to_string(w.ticks_per_revolution) +
         "\nspeed_noise_density: " + YamlNum(w.speed_noise_density) + "\n";
}

std::string DepthSensorYaml(const DepthCalibration& d, const std::string& comment) {
  return Head("depth", comment) + "depth_factor: " + YamlNum(d.depth_factor) +
         "\nmax_depth_m: " + YamlNum(d.max_depth_m) + "\n";
}

CameraCalibration ReadEurocCameraYaml(const std::filesystem::path& sensor_yaml) {
  const std::string file = sensor_yaml.string();
  MapReader m(file, LoadYaml(sensor_yaml), "");
  CheckSensorType(m, "camera");
  CameraCalibration out;
  out.name = NameFromPath(sensor_yaml, "cam");
  out.body_from_camera = ReadTransform(m, "T_BS", true);
  out.rate_hz = m.ReqDouble("rate_hz");
  if (!(out.rate_hz >= 0)) m.Fail(m.node()["rate_hz"], "key 'rate_hz': must be >= 0 (0: unknown)");
  const std::vector<double> res = m.ReqList("resolution", 2);
  for (double r : res)
    if (!(r >= 1 && r <= 100000 && r == std::floor(r)))
      m.Fail(m.node()["resolution"], "key 'resolution': width and height must be whole pixels from 1 to 100000");
  const std::vector<double> k = m.ReqList("intrinsics", 4);
  const std::string model = m.ReqString("camera_model");
  std::string distortion_model = "none";
  m.Opt("distortion_model", &distortion_model);
  std::vector<double> d;
  m.Opt("distortion_coefficients", &d);
  if (model != "pinhole")
    m.Fail(m.node()["camera_model"], "key 'camera_model': unsupported model '" + model +
                                         "' (only pinhole with radtan/equidistant distortion)");
  CameraModelType type = CameraModelType::kPinhole;
  WithLocation(file, m.node()["distortion_model"], "key 'distortion_model': ",
               [&] { type = CameraModelTypeFromString(distortion_model); });
  WithLocation(file, m.node()["intrinsics"], "", [&] {
    out.camera = MakeCameraModel(type, static_cast<int>(res[0]), static_cast<int>(res[1]), k[0],
                                 k[1], k[2], k[3], d);
  });
  return out;
}

ImuCalibration ReadEurocImuYaml(const std::filesystem::path& sensor_yaml) {
  const std::string file = sensor_yaml.string();
  MapReader m(file, LoadYaml(sensor_yaml), "");
  CheckSensorType(m, "imu");
  ImuCalibration out;
  out.name = NameFromPath(sensor_yaml, "imu");
  out.body_from_imu = ReadTransform(m, "T_BS", true);
  out.rate_hz = m.ReqDouble("rate_hz");
  out.noise.gyro_noise_density = m.ReqDouble("gyroscope_noise_density");
  out.noise.gyro_random_walk = m.ReqDouble("gyroscope_random_walk");
  out.noise.accel_noise_density = m.ReqDouble("accelerometer_noise_density");
  out.noise.accel_random_walk = m.ReqDouble("accelerometer_random_walk");
  // Each value checked at its own line, by the file's key.
  const std::pair<const char*, double> positive[] = {
      {"rate_hz", out.rate_hz},
      {"gyroscope_noise_density", out.noise.gyro_noise_density},
      {"gyroscope_random_walk", out.noise.gyro_random_walk},
      {"accelerometer_noise_density", out.noise.accel_noise_density},
      {"accelerometer_random_walk", out.noise.accel_random_walk}};
  for (const auto& [key, v] : positive)
    if (!(std::isfinite(v) && v > 0)) m.Fail(m.node()[key], std::string("key '") + key + "' must be finite and > 0");
  WithLocation(file, m.node(), "", [&] { out.noise.Check(); });
  return out;
}

WheelCalibration ReadWheelSensorYaml(const std::filesystem::path& sensor_yaml) {
  const std::string file = sensor_yaml.string();
  MapReader m(file, LoadYaml(sensor_yaml), "");
  CheckSensorType(m, "wheel");
  WheelCalibration out;
  out.body_from_wheel = ReadTransform(m, "T_BS", false);
  m.Opt("rate_hz", &out.rate_hz);
  out.radius_left_m = m.ReqDouble("radius_left_m");
  out.radius_right_m = m.ReqDouble("radius_right_m");
  out.baseline_m = m.ReqDouble("baseline_m");
  m.Opt("ticks_per_revolution", &out.ticks_per_revolution);
  m.Opt("speed_noise_density", &out.speed_noise_density);
  std::string comment;  // free text, ignored
  m.Opt("comment", &comment);
  m.Finish();
  WithLocation(file, m.node(), "", [&] { out.Check(); });
  return out;
}

DepthCalibration ReadDepthSensorYaml(const std::filesystem::path& sensor_yaml) {
  const std::string file = sensor_yaml.string();
  MapReader m(file, LoadYaml(sensor_yaml), "");
  CheckSensorType(m, "depth");
  DepthCalibration out;
  m.Opt("depth_factor", &out.depth_factor);
  m.Opt("max_depth_m", &out.max_depth_m);
  std::string comment;  // free text, ignored
  m.Opt("comment", &comment);
  m.Finish();
  if (!(out.depth_factor > 0)) m.Fail(m.node()["depth_factor"], "key 'depth_factor' must be > 0");
  if (!(out.max_depth_m > 0)) m.Fail(m.node()["max_depth_m"], "key 'max_depth_m' must be > 0");
  return out;
}

SensorRig ReadRigYaml(const std::filesystem::path& path) {
  const std::string file = path.string();
  MapReader root(file, LoadYaml(path), "");
  SensorRig rig;
  if (YAML::Node cams = root.Find("cameras")) {
    if (!cams.IsSequence()) root.Fail(cams, "key 'cameras' must be a list of cameras");
    std::set<std::string> names;
    for (size_t i = 0; i < cams.size(); ++i) {
      MapReader m(file, cams[i], "cameras[" + std::to_string(i) + "]");
      CameraCalibration cam;
      cam.name = "cam" + std::to_string(i);
      m.Opt("name", &cam.name);
      if (!names.insert(cam.name).second)
        m.Fail(m.node(), "duplicate camera name '" + cam.name + "'");
      const std::string model = m.ReqString("model");
      const int width = m.ReqInt("width");
      const int height = m.ReqInt("height");
      const std::vector<double> k = m.ReqList("intrinsics", 4);
      std::vector<double> d;
      m.Opt("distortion", &d);
      cam.body_from_camera = ReadTransform(m, "body_from_camera", false);
      m.Opt("rate_hz", &cam.rate_hz);
      m.Finish();
      WithLocation(file, m.node(), "cameras[" + std::to_string(i) + "]: ", [&] {
        CheckOption(cam.rate_hz >= 0, "rate_hz", "must be >= 0");
        cam.camera = MakeCameraModel(CameraModelTypeFromString(model), width, height, k[0], k[1],
                                     k[2], k[3], d);
      });
      rig.cameras.push_back(std::move(cam));
    }
  }
  if (YAML::Node node = root.Find("imu")) {
    MapReader m(file, node, "imu");
    ImuCalibration imu;
    imu.name = "imu0";
    m.Opt("name", &imu.name);
    MapVisitor visitor(&m);
    imu.noise.Visit(visitor);
    imu.body_from_imu = ReadTransform(m, "body_from_imu", false);
    m.Opt("rate_hz", &imu.rate_hz);
    m.Finish();
    WithLocation(file, node, "imu: ", [&] {
      imu.noise.Check();
      CheckOption(imu.rate_hz > 0, "rate_hz", "must be > 0");
    });
    rig.imu = imu;
  }
  if (YAML::Node node = root.Find("wheel")) {
    MapReader m(file, node, "wheel");
    WheelCalibration w;
    m.Opt("radius_left_m", &w.radius_left_m);
    m.Opt("radius_right_m", &w.radius_right_m);
    m.Opt("baseline_m", &w.baseline_m);
    m.Opt("ticks_per_revolution", &w.ticks_per_revolution);
    m.Opt("speed_noise_density", &w.speed_noise_density);
    w.body_from_wheel = ReadTransform(m, "body_from_wheel", false);
    m.Opt("rate_hz", &w.rate_hz);
    m.Finish();
    WithLocation(file, node, "wheel: ", [&] { w.Check(); });
    rig.wheel = w;
  }
  if (YAML::Node node = root.Find("depth")) {
    MapReader m(file, node, "depth");
    DepthCalibration d;
    m.Opt("depth_factor", &d.depth_factor);
    m.Opt("max_depth_m", &d.max_depth_m);
    m.Finish();
    WithLocation(file, node, "depth: ", [&] {
      CheckOption(d.depth_factor > 0, "depth_factor", "must be > 0");
      CheckOption(d.max_depth_m > 0, "max_depth_m", "must be > 0");
    });
    rig.depth = d;
  }
  root.Finish();
  return rig;
}

std::string RigToYaml(const SensorRig& rig) {
  std::ostringstream s;
  s << "# inspectmap sensor rig (see lib/sensors/calibration.h)\n";
  if (!rig.cameras.empty()) s << "cameras:\n";
  for (const auto& c : rig.cameras) {
    IM_CHECK(c.camera != nullptr);
    const CameraModel& cam = *c.camera;
    s << "  - name: " << Quoted(c.name) << "\n"
      << "    model: " << ToString(cam.type()) << "\n"
      << "    width: " << cam.width() << "  # [px]\n"
      << "    height: " << cam.height() << "  # [px]\n"
      << "    intrinsics: " << NumList({cam.fx(), cam.fy(), cam.cx(), cam.cy()})
      << "  # fx fy cx cy [px]\n"
      << "    distortion: " << NumList(cam.distortion()) << "\n"
      << "    body_from_camera: " << TransformYaml(c.body_from_camera) << "  # [m]\n"
      << "    rate_hz: " << Num(c.rate_hz) << "\n";
  }
  if (rig.imu) {
    const ImuCalibration& imu = *rig.imu;
    s << "imu:\n  name: " << Quoted(imu.name) << "\n";
    const ImuNoise& noise = imu.noise;
    s << "  gyro_noise_density: " << Num(noise.gyro_noise_density) << "  # [rad/s/sqrt(Hz)]\n"
      << "  gyro_random_walk: " << Num(noise.gyro_random_walk) << "  # [rad/s^2/sqrt(Hz)]\n"
      << "  accel_noise_density: " << Num(noise.accel_noise_density) << "  # [m/s^2/sqrt(Hz)]\n"
      << "  accel_random_walk: " << Num(noise.accel_random_walk) << "  # [m/s^3/sqrt(Hz)]\n"
      << "  body_from_imu: " << TransformYaml(imu.body_from_imu) << "  # [m]\n"
      << "  rate_hz: " << Num(imu.rate_hz) << "\n";
  }
  if (rig.wheel) {
    const WheelCalibration& w = *rig.wheel;
    s << "wheel:\n"
      << "  radius_left_m: " << Num(w.radius_left_m) << "\n"
      << "  radius_right_m: " << Num(w.radius_right_m) << "\n"
      << "  baseline_m: " << Num(w.baseline_m) << "\n"
      << "  ticks_per_revolution: " << w.ticks_per_revolution << "  # 0 = angular speed [rad/s]\n"
      << "  speed_noise_density: " << Num(w.speed_noise_density) << "  # [m/s/sqrt(Hz)]\n"
      << "  body_from_wheel: " << TransformYaml(w.body_from_wheel) << "  # [m]\n"
      << "  rate_hz: " << Num(w.rate_hz) << "\n";
  }
  if (rig.depth) {
    s << "depth:\n"
      << "  depth_factor: " << Num(rig.depth->depth_factor) << "  # raw units per metre\n"
      << "  max_depth_m: " << Num(rig.depth->max_depth_m) << "\n";
  }
  return s.str();
}

std::vector<Eigen::Matrix<double, 3, 4>> ReadKittiCalib(const std::filesystem::path& calib_txt) {
  TextFileReader reader(calib_txt);
  std::vector<std::optional<Eigen::Matrix<double, 3, 4>>> found;
  std::vector<std::string_view> fields;
  int unlabelled = 0;
  while (reader.Next(&fields)) {
    const std::string& line = reader.line();
    const size_t colon = line.find(':');
    int index = -1;
    std::vector<std::string_view> numbers;
    if (colon != std::string::npos) {
      std::string label = line.substr(0, colon);
      label.erase(0, label.find_first_not_of(" \t"));
      label.erase(label.find_last_not_of(" \t") + 1);
      if (label.size() == 2 && label[0] == 'P' && label[1] >= '0' && label[1] <= '9')
        index = label[1] - '0';
      else
        continue;  // Tr:, Tr_imu_velo:, R0_rect:, ... are not needed here.
      numbers = SplitFields(std::string_view(line).substr(colon + 1));
    } else {
      index = unlabelled++;
      if (index >= 4) continue;  // An unlabelled fifth line is Tr.
      numbers = fields;
    }
    if (numbers.size() != 12)
      reader.Fail("expected 12 numbers for P" + std::to_string(index) + ", found " +
                  std::to_string(numbers.size()));
    Eigen::Matrix<double, 3, 4> P;
    for (int i = 0; i < 12; ++i) P(i / 4, i % 4) = reader.ParseDouble(numbers[i], i + 1);
    if (static_cast<int>(found.size()) <= index) found.resize(index + 1);
    if (found[index]) reader.Fail("P" + std::to_string(index) + " given twice");
    found[index] = P;
  }
  std::vector<Eigen::Matrix<double, 3, 4>> out;
  for (size_t i = 0; i < found.size(); ++i) {
    if (!found[i])
      throw InputError(calib_txt.string(), 0, "missing P" + std::to_string(i));
    out.push_back(*found[i]);
  }
  if (out.empty()) throw InputError(calib_txt.string(), 0, "no projection matrix P0 found");
  return out;
}

}  // namespace inspectmap
