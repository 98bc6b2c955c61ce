#include "bag/bag_import.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "bag/ros_messages.h"
#include "io/trajectory.h"
#include "sensors/calibration.h"
#include "sensors/camera.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {
namespace fs = std::filesystem;

void BagImportOptions::Check() const {
  auto fail = [](const std::string& name, const std::string& what) {
    throw InputError("import option " + name + " " + what);
  };
  if (!(wheel_radius_m >= 0) || !std::isfinite(wheel_radius_m)) fail("wheel_radius_m", "must be >= 0");
  if (!(wheel_baseline_m >= 0) || !std::isfinite(wheel_baseline_m))
    fail("wheel_baseline_m", "must be >= 0");
  if ((wheel_radius_m > 0) != (wheel_baseline_m > 0))
    fail("wheel_radius_m / wheel_baseline_m", "must be given together");
  if (!(depth_factor > 0) || !std::isfinite(depth_factor)) fail("depth_factor", "must be > 0");
  if (png_compression < 0 || png_compression > 9) fail("png_compression", "must be 0..9");
  if (!(gap_factor > 1)) fail("gap_factor", "must be > 1");
  if (!(header_record_warn_s > 0)) fail("header_record_warn_s", "must be > 0");
}

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsImageType(const std::string& t) {
  return t == "sensor_msgs/Image" || t == "sensor_msgs/CompressedImage";
}

// The topic for one stream: named by the option, or chosen by type (see the header).
int ChooseTopic(const BagReader& bag, const std::string& option, const std::string& flag,
                const std::string& what, const std::function<bool(const BagTopic&)>& fits,
                const std::vector<std::string>& prefer) {
  if (option == "-") return -1;
  if (!option.empty()) {
    const int i = bag.FindTopic(option);
    if (i < 0) throw InputError(bag.path().string(), 0, "no topic " + option + " (" + flag + ")");
    const BagTopic& t = bag.topics()[static_cast<size_t>(i)];
    if (!fits(t))
      throw InputError(bag.path().string(), 0,
                       "topic " + t.name + " is " + t.type + ", not " + what + " (" + flag + ")");
    return i;
  }
  std::vector<int> c;
  for (size_t i = 0; i < bag.topics().size(); ++i)
    if (fits(bag.topics()[i])) c.push_back(static_cast<int>(i));
  // "X" and "X/compressed" (image_transport): the raw one.
  if (c.size() > 1) {
    std::vector<int> raw;
    for (int i : c) {
      const std::string& n = bag.topics()[static_cast<size_t>(i)].name;
      const bool has_raw = n.ends_with("/compressed") &&
                           bag.FindTopic(n.substr(0, n.size() - 11)) >= 0 &&
                           fits(bag.topics()[static_cast<size_t>(bag.FindTopic(n.substr(0, n.size() - 11)))]);
      if (!has_raw) raw.push_back(i);
    }
    c = raw;
  }
  if (c.size() <= 1) return c.empty() ? -1 : c.front();
  for (const std::string& word : prefer) {
    std::vector<int> m;
    for (int i : c)
      if (Lower(bag.topics()[static_cast<size_t>(i)].name).find(word) != std::string::npos)
        m.push_back(i);
    if (m.size() == 1) return m.front();
  }
  std::string list;
  for (int i : c) list += (list.empty() ? "" : ", ") + bag.topics()[static_cast<size_t>(i)].name;
  throw InputError(bag.path().string(), 0,
                   "several " + what + " topics (" + list + "): choose one with " + flag);
}

// Static transforms (/tf_static), child -> (parent, parent_from_child).
struct StaticTf {
  std::map<std::string, std::pair<std::string, SE3>> links;
  static std::string Strip(const std::string& f) { return f.starts_with('/') ? f.substr(1) : f; }
  // a_from_b through the tree, nullopt when not linked.
  std::optional<SE3> Lookup(std::string a, std::string b) const {
    a = Strip(a), b = Strip(b);
    auto root_from = [&](std::string f, std::vector<std::pair<std::string, SE3>>* path) {
      SE3 acc;
      std::set<std::string> seen{f};
      path->push_back({f, acc});
      while (links.count(f)) {
        const auto& [parent, p_from_c] = links.at(f);
        acc = p_from_c * acc;
        f = parent;
        if (!seen.insert(f).second) break;
        path->push_back({f, acc});  // f_from_start
      }
    };
    std::vector<std::pair<std::string, SE3>> pa, pb;
    root_from(a, &pa);
    root_from(b, &pb);
    for (const auto& [fa, x_from_a] : pa)
      for (const auto& [fb, x_from_b] : pb)
        if (fa == fb) return x_from_a.inverse() * x_from_b;
    return std::nullopt;
  }
};

// Per-stream stamp bookkeeping.
struct Stamps {
  std::vector<TimeNs> header, record;
  void Add(TimeNs h, TimeNs r) {
    header.push_back(h);
    record.push_back(r);
  }
  void Fill(ImportedStream* s, double gap_factor) const {
    s->messages = header.size();
    for (size_t i = 1; i < header.size(); ++i) s->reordered += header[i] < header[i - 1];
    std::vector<TimeNs> h = header;
    std::sort(h.begin(), h.end());
    std::vector<double> steps;
    for (size_t i = 1; i < h.size(); ++i) {
      if (h[i] == h[i - 1]) {
        ++s->duplicates;
      } else {
        steps.push_back(NsToSeconds(h[i] - h[i - 1]));
      }
    }
    if (!steps.empty()) {
      std::vector<double> sorted = steps;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                       sorted.end());
      const double median = sorted[sorted.size() / 2];
      s->rate_hz = median > 0 ? 1.0 / median : 0;
      for (double d : steps) {
        if (d > gap_factor * median) ++s->gaps;
        s->max_gap_s = std::max(s->max_gap_s, d);
      }
    }
    if (!header.empty()) {
      std::vector<double> off;
      for (size_t i = 0; i < header.size(); ++i) off.push_back(NsToSeconds(header[i] - record[i]));
      for (double o : off) s->max_abs_header_minus_record_s = std::max(s->max_abs_header_minus_record_s, std::abs(o));
      std::nth_element(off.begin(), off.begin() + static_cast<std::ptrdiff_t>(off.size() / 2), off.end());
      s->median_header_minus_record_s = off[off.size() / 2];
    }
  }
};

// sensor_msgs/Image -> an OpenCV image ready for PNG (BGR, grey or 16-bit).
cv::Mat ImageToMat(const RosImage& im, bool depth, double depth_factor, const std::string& where) {
  const std::string e = im.encoding;
  int type = -1, code = -1;
  if (e == "mono8" || e == "8UC1") type = CV_8UC1;
  else if (e == "rgb8" || e == "bgr8" || e == "8UC3") type = CV_8UC3, code = e == "rgb8" ? cv::COLOR_RGB2BGR : -1;
  else if (e == "rgba8") type = CV_8UC4, code = cv::COLOR_RGBA2BGR;
  else if (e == "bgra8") type = CV_8UC4, code = cv::COLOR_BGRA2BGR;
  else if (e == "mono16" || e == "16UC1") type = CV_16UC1;
  else if (e == "32FC1") type = CV_32FC1;
  else if (e == "bayer_rggb8") type = CV_8UC1, code = cv::COLOR_BayerBG2BGR;
  else if (e == "bayer_bggr8") type = CV_8UC1, code = cv::COLOR_BayerRG2BGR;
  else if (e == "bayer_gbrg8") type = CV_8UC1, code = cv::COLOR_BayerGR2BGR;
  else if (e == "bayer_grbg8") type = CV_8UC1, code = cv::COLOR_BayerGB2BGR;
  else if (e == "yuv422" || e == "uyvy") type = CV_8UC2, code = cv::COLOR_YUV2BGR_UYVY;
  else if (e == "yuv422_yuy2" || e == "yuyv") type = CV_8UC2, code = cv::COLOR_YUV2BGR_YUYV;
  if (type < 0)
    throw InputError(where + ": image encoding '" + e + "' is not supported (mono8, rgb8, bgr8, "
                     "rgba8, bgra8, mono16, 16UC1, 32FC1, bayer_*8, yuv422)");
  const size_t row = static_cast<size_t>(im.width) * CV_ELEM_SIZE(type);
  if (im.width == 0 || im.height == 0 || im.step < row ||
      im.data.size() < static_cast<size_t>(im.step) * im.height)
    throw InputError(where + ": image data (" + std::to_string(im.data.size()) +
                     " bytes) shorter than step x height (" + std::to_string(im.step) + " x " +
                     std::to_string(im.height) + ")");
  cv::Mat view(static_cast<int>(im.height), static_cast<int>(im.width), type,
               const_cast<uint8_t*>(im.data.data()), im.step);
  cv::Mat out;
  if (im.big_endian && CV_ELEM_SIZE1(type) > 1) {
    out = view.clone();
    if (CV_ELEM_SIZE1(type) == 2) {
      for (int r = 0; r < out.rows; ++r) {
        auto* p = out.ptr<uint16_t>(r);
        for (int c = 0; c < out.cols; ++c) p[c] = static_cast<uint16_t>((p[c] >> 8) | (p[c] << 8));
      }
    } else {
      for (int r = 0; r < out.rows; ++r) {
        auto* p = out.ptr<uint32_t>(r);
        for (int c = 0; c < out.cols; ++c) p[c] = __builtin_bswap32(p[c]);
      }
    }
    view = out;
  }
  if (type == CV_32FC1) {  // metres -> 16-bit units; invalid (NaN, <= 0, too far) -> 0
    cv::Mat d(view.size(), CV_16UC1);
    for (int r = 0; r < view.rows; ++r) {
      const float* s = view.ptr<float>(r);
      uint16_t* o = d.ptr<uint16_t>(r);
      for (int c = 0; c < view.cols; ++c) {
        const double v = static_cast<double>(s[c]) * depth_factor;
        o[c] = std::isfinite(v) && v > 0 && v < 65535.5 ? static_cast<uint16_t>(std::lround(v)) : 0;
      }
    }
    return d;
  }
  if (depth && type != CV_16UC1)
    throw InputError(where + ": a depth image must be 16UC1, mono16 or 32FC1, not " + e);
  if (code >= 0) {
    cv::cvtColor(view, out, code);
    return out;
  }
  return view;  // written before the message buffer changes
}

// One camera-like stream (cam0, cam1, depth0).
struct ImageStream {
  int topic = -1;
  std::string name;  // "cam0"
  bool depth = false;
  Stamps stamps;
  std::set<TimeNs> seen;
  std::vector<std::pair<TimeNs, std::string>> rows;
  int width = 0, height = 0;
  std::string frame_id;
};

std::string Csv(const std::vector<std::pair<TimeNs, std::string>>& rows, const std::string& head) {
  std::string out = head + "\n";
  for (const auto& [t, r] : rows) out += std::to_string(t) + "," + r + "\n";
  return out;
}

std::string G(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

}  // namespace

BagImportReport ImportBag(const fs::path& bag_path, const fs::path& out,
                          const BagImportOptions& o, const ProgressFn& progress) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<BagReader> bag = BagReader::Open(bag_path);
  const std::string bag_name = bag_path.string();
  if (fs::exists(out) && !o.overwrite)
    throw InputError(out.string(), 0, "the output exists (remove it, or import with --overwrite)");

  auto type_is = [](const char* t) { return [t](const BagTopic& x) { return x.type == t; }; };
  auto is_colour = [](const BagTopic& t) {
    return IsImageType(t.type) && Lower(t.name).find("depth") == std::string::npos;
  };
  auto is_depth = [](const BagTopic& t) {
    return IsImageType(t.type) && Lower(t.name).find("depth") != std::string::npos;
  };
  ImageStream cam0, cam1, depth0;
  cam0.name = "cam0", cam1.name = "cam1", depth0.name = "depth0", depth0.depth = true;
  cam0.topic = ChooseTopic(*bag, o.image_topic, "--image-topic", "image", is_colour,
                           {"left", "cam0", "color", "rgb", "image_raw", "image_rect"});
  cam1.topic = o.image1_topic.empty() ? -1
                                      : ChooseTopic(*bag, o.image1_topic, "--image1-topic", "image",
                                                    [](const BagTopic& t) { return IsImageType(t.type); }, {});
  depth0.topic = ChooseTopic(*bag, o.depth_topic, "--depth-topic", "depth image", is_depth,
                             {"aligned", "registered", "image_raw", "image_rect"});
  const int imu = ChooseTopic(*bag, o.imu_topic, "--imu-topic", "IMU", type_is("sensor_msgs/Imu"),
                              {"imu0", "imu/data", "data_raw"});
  // CameraInfo: the one in the image topic's namespace, else the only one.
  auto info_for = [&](const ImageStream& s, const std::string& option, const std::string& flag) {
    if (!option.empty() || s.topic < 0)
      return s.topic < 0 && option.empty()
                 ? -1
                 : ChooseTopic(*bag, option, flag, "camera info", type_is("sensor_msgs/CameraInfo"), {});
    std::string ns = bag->topics()[static_cast<size_t>(s.topic)].name;
    if (ns.ends_with("/compressed")) ns = ns.substr(0, ns.size() - 11);
    ns = ns.substr(0, ns.rfind('/'));
    const int same = bag->FindTopic(ns + "/camera_info");
    if (same >= 0 && bag->topics()[static_cast<size_t>(same)].type == "sensor_msgs/CameraInfo") return same;
    try {
      return ChooseTopic(*bag, "", flag, "camera info", type_is("sensor_msgs/CameraInfo"), {});
    } catch (const InputError&) {
      return -1;  // several, none in the namespace: said below
    }
  };
  const int cam0_info = info_for(cam0, o.camera_info_topic, "--camera-info-topic");
  const int cam1_info = cam1.topic < 0 && o.camera1_info_topic.empty()
                            ? -1
                            : ChooseTopic(*bag, o.camera1_info_topic, "--camera1-info-topic",
                                          "camera info", type_is("sensor_msgs/CameraInfo"), {});
  const int odom = ChooseTopic(*bag, o.odom_topic, "--odom-topic", "odometry",
                               type_is("nav_msgs/Odometry"), {"wheel", "/odom"});
  const int joints = ChooseTopic(*bag, o.joint_topic, "--joint-topic", "joint state",
                                 type_is("sensor_msgs/JointState"), {"wheel", "joint_states"});
  const int gt = o.gt_topic.empty() || o.gt_topic == "-"
                     ? -1
                     : ChooseTopic(*bag, o.gt_topic, "--gt-topic", "a pose",
                                   [](const BagTopic& t) { return IsPoseType(t.type); }, {});
  const int tf_static = bag->FindTopic("/tf_static");
  if (cam0.topic < 0 && imu < 0 && depth0.topic < 0 && odom < 0 && joints < 0 && gt < 0)
    throw InputError(bag_name, 0,
                     "nothing to import: no image, depth, IMU, odometry, joint state or --gt-topic "
                     "topic");

  // Staging folder.
  fs::path staging = out;
  staging += ".partial";
  fs::remove_all(staging);
  // A failure on the way (bad message, unsupported encoding) leaves nothing behind.
  struct RemoveOnThrow {
    fs::path dir;
    ~RemoveOnThrow() {
      std::error_code ec;
      if (std::uncaught_exceptions() > 0) fs::remove_all(dir, ec);
    }
  } cleanup{staging};
  const fs::path mav0 = staging / "mav0";
  for (ImageStream* s : {&cam0, &cam1, &depth0})
    if (s->topic >= 0) fs::create_directories(mav0 / s->name / "data");

  std::vector<size_t> chosen;
  std::map<size_t, std::string> role;
  auto take = [&](int t, const std::string& r) {
    if (t < 0) return;
    if (!role.count(static_cast<size_t>(t))) chosen.push_back(static_cast<size_t>(t));
    role[static_cast<size_t>(t)] = r;
  };
  take(cam0.topic, "cam0"), take(cam1.topic, "cam1"), take(depth0.topic, "depth0");
  take(imu, "imu0"), take(cam0_info, "cam0_info"), take(cam1_info, "cam1_info");
  take(odom, "odom"), take(joints, "joints"), take(gt, "gt"), take(tf_static, "tf_static");
  BagImportReport report;
  report.format = bag->format();
  for (size_t i = 0; i < bag->topics().size(); ++i)
    if (!role.count(i)) report.skipped.push_back(bag->topics()[i].name + " (" + bag->topics()[i].type + ")");

  std::vector<std::pair<TimeNs, std::string>> imu_rows;
  Stamps imu_stamps, odom_stamps, joint_stamps, gt_stamps;
  std::string imu_frame;
  std::optional<RosCameraInfo> info0, info1;
  StaticTf tf;
  Trajectory odom_traj, gt_traj;
  struct Twist {
    TimeNs t;
    double v, w;
  };
  std::vector<Twist> twists;
  struct Joint {
    TimeNs t;
    double left_pos, right_pos, left_vel, right_vel;
    bool has_vel;
  };
  std::vector<Joint> joint_rows;
  int left_index = -1, right_index = -1;
  std::vector<int> png_params{cv::IMWRITE_PNG_COMPRESSION, o.png_compression};
  int64_t total = 0;
  for (size_t t : chosen) total += static_cast<int64_t>(bag->topics()[t].count);
  int64_t done = 0;

  auto where = [&](const BagTopic& t, size_t n) {
    return bag_name + ": " + t.name + " message " + std::to_string(n);
  };
  // PNG encoding is most of the time: batches encoded on every core (the files do not
  // depend on the order).
  constexpr size_t kPngBatch = 16;
  std::vector<std::pair<fs::path, cv::Mat>> pending_png;
  auto flush_png = [&] {
    std::atomic<bool> failed{false};
    tbb::parallel_for(size_t{0}, pending_png.size(), [&](size_t i) {
      if (!cv::imwrite(pending_png[i].first.string(), pending_png[i].second, png_params))
        failed = true;
    });
    if (failed) throw RuntimeError("cannot write the images in " + (mav0.string()));
    pending_png.clear();
  };
  std::map<size_t, size_t> counts;
  report.read = bag->Read(chosen, [&](const BagMessage& m) {
    const BagTopic& topic = bag->topics()[m.topic];
    const size_t n = ++counts[m.topic];
    const std::string& r = role.at(m.topic);
    try {
      if (r == "cam0" || r == "cam1" || r == "depth0") {
        ImageStream& s = r == "cam0" ? cam0 : r == "cam1" ? cam1 : depth0;
        TimeNs stamp;
        std::string file;
        if (topic.type == "sensor_msgs/CompressedImage") {
          const RosCompressedImage c = DecodeCompressedImage(topic.encoding, m.data);
          stamp = c.header.stamp_ns;
          s.frame_id = c.header.frame_id;
          s.stamps.Add(stamp, m.record_ns);
          if (!s.seen.insert(stamp).second) return true;
          const std::string f = Lower(c.format);
          std::span<const uint8_t> bytes = c.data;
          std::string ext = f.find("png") != std::string::npos ? ".png" : ".jpg";
          if (f.find("compresseddepth") != std::string::npos) {  // 12-byte config header
            if (bytes.size() < 12) throw InputError(where(topic, n) + ": compressedDepth too short");
            bytes = bytes.subspan(12);
            ext = ".png";
          }
          file = std::to_string(stamp) + ext;
          if (s.width == 0) {
            const cv::Mat probe = cv::imdecode(
                cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<uint8_t*>(bytes.data())),
                cv::IMREAD_UNCHANGED);
            if (probe.empty()) throw InputError(where(topic, n) + ": the compressed image does not decode");
            s.width = probe.cols, s.height = probe.rows;
          }
          AtomicFileWriter w(mav0 / s.name / "data" / file, true);
          w.stream().write(reinterpret_cast<const char*>(bytes.data()),
                           static_cast<std::streamsize>(bytes.size()));
          w.Commit();
        } else {
          const RosImage im = DecodeImage(topic.encoding, m.data);
          stamp = im.header.stamp_ns;
          s.frame_id = im.header.frame_id;
          s.stamps.Add(stamp, m.record_ns);
          if (!s.seen.insert(stamp).second) return true;
          cv::Mat mat = ImageToMat(im, s.depth, o.depth_factor, where(topic, n));
          if (mat.data == im.data.data()) mat = mat.clone();  // the message buffer is reused
          s.width = mat.cols, s.height = mat.rows;
          file = std::to_string(stamp) + ".png";
          pending_png.push_back({mav0 / s.name / "data" / file, std::move(mat)});
          if (pending_png.size() >= kPngBatch) flush_png();
        }
        s.rows.push_back({stamp, file});
      } else if (r == "imu0") {
        const RosImu u = DecodeImu(topic.encoding, m.data);
        imu_frame = u.header.frame_id;
        imu_stamps.Add(u.header.stamp_ns, m.record_ns);
        const Eigen::Vector3d& w = u.angular_velocity;
        const Eigen::Vector3d& a = u.linear_acceleration;
        if (!w.allFinite() || !a.allFinite())
          throw InputError(where(topic, n) + ": non-finite IMU reading");
        imu_rows.push_back({u.header.stamp_ns, G(w.x()) + "," + G(w.y()) + "," + G(w.z()) + "," +
                                                   G(a.x()) + "," + G(a.y()) + "," + G(a.z())});
      } else if (r == "cam0_info" || r == "cam1_info") {
        (r == "cam0_info" ? info0 : info1) = DecodeCameraInfo(topic.encoding, m.data);
      } else if (r == "odom") {
        const RosOdometry od = DecodeOdometry(topic.encoding, m.data);
        odom_stamps.Add(od.pose.header.stamp_ns, m.record_ns);
        odom_traj.poses.push_back({od.pose.header.stamp_ns, od.pose.pose, {}, {}, {}});
        twists.push_back({od.pose.header.stamp_ns, od.linear_velocity.x(), od.angular_velocity.z()});
      } else if (r == "joints") {
        const RosJointState js = DecodeJointState(topic.encoding, m.data);
        joint_stamps.Add(js.header.stamp_ns, m.record_ns);
        if (left_index < 0 || right_index < 0) {
          for (size_t k = 0; k < js.name.size(); ++k) {
            const std::string nm = Lower(js.name[k]);
            if (o.left_joint.empty() ? nm.find("left") != std::string::npos : js.name[k] == o.left_joint)
              left_index = static_cast<int>(k);
            if (o.right_joint.empty() ? nm.find("right") != std::string::npos : js.name[k] == o.right_joint)
              right_index = static_cast<int>(k);
          }
        }
        if (left_index >= 0 && right_index >= 0 &&
            static_cast<size_t>(std::max(left_index, right_index)) < js.position.size()) {
          const bool vel = js.velocity.size() == js.position.size();
          joint_rows.push_back({js.header.stamp_ns, js.position[left_index], js.position[right_index],
                                vel ? js.velocity[left_index] : 0, vel ? js.velocity[right_index] : 0, vel});
        }
      } else if (r == "gt") {
        for (const RosStampedPose& p : DecodePoses(topic.type, topic.encoding, m.data)) {
          gt_stamps.Add(p.header.stamp_ns, m.record_ns);
          gt_traj.poses.push_back({p.header.stamp_ns, p.pose, {}, {}, {}});
        }
      } else if (r == "tf_static") {
        for (const RosStampedPose& p : DecodePoses(topic.type, topic.encoding, m.data))
          tf.links[StaticTf::Strip(p.child_frame_id)] = {StaticTf::Strip(p.header.frame_id), p.pose};
      }
    } catch (const InputError& e) {
      if (!e.file().empty() || e.message().find(bag_name) != std::string::npos) throw;
      throw InputError(where(topic, n) + ": " + e.message());
    }
    if (progress && (++done % 256 == 0 || done == total)) progress(done, total);
    return true;
  });
  flush_png();
  report.truncated = report.read.truncated;
  if (report.truncated) report.warnings.push_back(report.read.truncation);

  // Body frame and extrinsics.
  const std::string body = !o.body_frame.empty() ? o.body_frame
                           : !imu_frame.empty()  ? imu_frame
                                                 : "base_link";
  auto body_from = [&](const std::string& frame, const std::string& what) {
    if (frame.empty() || StaticTf::Strip(frame) == StaticTf::Strip(body)) return SE3();
    if (const auto p = tf.Lookup(body, frame)) return *p;
    report.warnings.push_back(what + ": no /tf_static link from '" + body + "' to '" + frame +
                              "': T_BS written as the identity, set it in sensor.yaml");
    return SE3();
  };

  // Cameras.
  auto write_camera = [&](ImageStream& s, const std::optional<RosCameraInfo>& info) {
    if (s.topic < 0) return;
    ImportedStream st;
    st.topic = bag->topics()[static_cast<size_t>(s.topic)].name;
    st.type = bag->topics()[static_cast<size_t>(s.topic)].type;
    st.output = "mav0/" + s.name;
    s.stamps.Fill(&st, o.gap_factor);
    std::sort(s.rows.begin(), s.rows.end());
    st.written = s.rows.size();
    WriteFileAtomic(mav0 / s.name / "data.csv", Csv(s.rows, "#timestamp [ns],filename"));
    if (s.depth) {
      DepthCalibration d;
      d.depth_factor = o.depth_factor;
      WriteFileAtomic(mav0 / s.name / "sensor.yaml",
                      DepthSensorYaml(d, "imported from " + st.topic + "; registered to cam0 assumed"));
    } else if (info && info->width > 0) {
      const std::string model = info->distortion_model;
      std::vector<double> dist = info->d;
      CameraModelType type = CameraModelType::kRadTan;
      if (model == "equidistant" || model == "fisheye") {
        type = CameraModelType::kEquidistant;
      } else if (model != "plumb_bob" && model != "rational_polynomial" && !model.empty()) {
        throw InputError(bag_name + ": " + st.topic + ": distortion model '" + model +
                         "' is not supported (plumb_bob, rational_polynomial, equidistant)");
      }
      if (model == "rational_polynomial" && dist.size() > 5) {
        if (std::any_of(dist.begin() + 5, dist.end(), [](double v) { return v != 0; }))
          report.warnings.push_back(st.topic + ": rational_polynomial k4..k6 dropped (radtan keeps 5)");
        dist.resize(5);
      }
      while (type == CameraModelType::kRadTan && dist.size() > 4 && dist.back() == 0) dist.pop_back();
      if (std::all_of(dist.begin(), dist.end(), [](double v) { return v == 0; })) {
        dist.clear();
        type = CameraModelType::kPinhole;
      }
      CameraCalibration c;
      c.name = s.name;
      c.rate_hz = st.rate_hz;
      c.body_from_camera = body_from(s.frame_id.empty() ? info->header.frame_id : s.frame_id, s.name);
      c.camera = MakeCameraModel(type, static_cast<int>(info->width), static_cast<int>(info->height),
                                 info->k[0], info->k[4], info->k[2], info->k[5], dist);
      if (s.width > 0 && (s.width != static_cast<int>(info->width) || s.height != static_cast<int>(info->height)))
        report.warnings.push_back(st.topic + ": images are " + std::to_string(s.width) + "x" +
                                  std::to_string(s.height) + " but the CameraInfo says " +
                                  std::to_string(info->width) + "x" + std::to_string(info->height));
      WriteFileAtomic(mav0 / s.name / "sensor.yaml",
                      EurocCameraYaml(c, "imported from " + st.topic + " and its CameraInfo"));
    } else {
      report.warnings.push_back(st.topic + ": no sensor_msgs/CameraInfo: " + s.name +
                                "/sensor.yaml not written (track with --calibration RIG.yaml)");
    }
    report.streams.push_back(st);
  };
  write_camera(cam0, info0);
  write_camera(cam1, info1);
  write_camera(depth0, std::nullopt);

  // IMU.
  if (imu >= 0) {
    ImportedStream st;
    st.topic = bag->topics()[static_cast<size_t>(imu)].name;
    st.type = "sensor_msgs/Imu";
    st.output = "mav0/imu0";
    imu_stamps.Fill(&st, o.gap_factor);
    std::stable_sort(imu_rows.begin(), imu_rows.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    imu_rows.erase(std::unique(imu_rows.begin(), imu_rows.end(),
                               [](const auto& a, const auto& b) { return a.first == b.first; }),
                   imu_rows.end());
    st.written = imu_rows.size();
    WriteFileAtomic(mav0 / "imu0" / "data.csv",
                    Csv(imu_rows, "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],"
                                  "w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],"
                                  "a_RS_S_z [m s^-2]"));
    ImuCalibration c;
    c.rate_hz = st.rate_hz > 0 ? st.rate_hz : 200;
    c.body_from_imu = body_from(imu_frame, "imu0");
    WriteFileAtomic(mav0 / "imu0" / "sensor.yaml",
                    EurocImuYaml(c, "imported from " + st.topic +
                                        "; the noise figures are not in a bag: these are "
                                        "placeholders (ADIS16448), set your IMU's"));
    report.streams.push_back(st);
  }

  // Wheels: JointState, else the odometry's twist; only with a calibration.
  const bool wheel_cal = o.wheel_radius_m > 0 && o.wheel_baseline_m > 0;
  std::vector<std::pair<TimeNs, std::string>> wheel_rows;
  std::string wheel_source;
  if (joints >= 0 && !joint_rows.empty()) {
    std::sort(joint_rows.begin(), joint_rows.end(), [](const Joint& a, const Joint& b) { return a.t < b.t; });
    for (size_t i = 0; i < joint_rows.size(); ++i) {
      const Joint& j = joint_rows[i];
      if (j.has_vel) {
        wheel_rows.push_back({j.t, G(j.left_vel) + "," + G(j.right_vel)});
      } else if (i > 0 && j.t > joint_rows[i - 1].t) {
        const double dt = NsToSeconds(j.t - joint_rows[i - 1].t);
        wheel_rows.push_back({j.t, G((j.left_pos - joint_rows[i - 1].left_pos) / dt) + "," +
                                       G((j.right_pos - joint_rows[i - 1].right_pos) / dt)});
      }
    }
    wheel_source = bag->topics()[static_cast<size_t>(joints)].name;
  } else if (joints >= 0) {
    report.warnings.push_back(bag->topics()[static_cast<size_t>(joints)].name +
                              ": no joints named like left / right (--left-joint, --right-joint)");
  }
  if (wheel_rows.empty() && odom >= 0 && wheel_cal) {
    std::sort(twists.begin(), twists.end(), [](const Twist& a, const Twist& b) { return a.t < b.t; });
    for (const Twist& t : twists) {
      const double l = (t.v - t.w * o.wheel_baseline_m / 2) / o.wheel_radius_m;
      const double r = (t.v + t.w * o.wheel_baseline_m / 2) / o.wheel_radius_m;
      wheel_rows.push_back({t.t, G(l) + "," + G(r)});
    }
    wheel_source = bag->topics()[static_cast<size_t>(odom)].name + " (twist)";
  }
  if (!wheel_rows.empty() && wheel_cal) {
    ImportedStream st;
    st.topic = wheel_source;
    st.type = joints >= 0 && !joint_rows.empty() ? "sensor_msgs/JointState" : "nav_msgs/Odometry";
    st.output = "mav0/wheel0";
    (joints >= 0 && !joint_rows.empty() ? joint_stamps : odom_stamps).Fill(&st, o.gap_factor);
    wheel_rows.erase(std::unique(wheel_rows.begin(), wheel_rows.end(),
                                 [](const auto& a, const auto& b) { return a.first == b.first; }),
                     wheel_rows.end());
    st.written = wheel_rows.size();
    WriteFileAtomic(mav0 / "wheel0" / "data.csv",
                    Csv(wheel_rows, "#timestamp [ns],left [rad s^-1],right [rad s^-1]"));
    WheelCalibration w;
    w.radius_left_m = w.radius_right_m = o.wheel_radius_m;
    w.baseline_m = o.wheel_baseline_m;
    w.rate_hz = st.rate_hz > 0 ? st.rate_hz : 100;
    WriteFileAtomic(mav0 / "wheel0" / "sensor.yaml",
                    WheelSensorYaml(w, "imported from " + wheel_source + "; radius and baseline as given"));
    report.streams.push_back(st);
  } else if (!wheel_rows.empty() || (odom >= 0 && !twists.empty())) {
    report.warnings.push_back("wheel speeds available (" +
                              (wheel_source.empty() ? bag->topics()[static_cast<size_t>(odom)].name
                                                    : wheel_source) +
                              ") but not written: give --wheel-radius and --wheel-baseline");
  }

  // Poses: odometry and ground truth (sorted, repeats dropped).
  auto write_poses = [&](Trajectory& t, Stamps& stamps, int topic, const fs::path& file,
                         const std::string& output) {
    if (topic < 0 || t.empty()) return;
    ImportedStream st;
    st.topic = bag->topics()[static_cast<size_t>(topic)].name;
    st.type = bag->topics()[static_cast<size_t>(topic)].type;
    st.output = output;
    stamps.Fill(&st, o.gap_factor);
    std::stable_sort(t.poses.begin(), t.poses.end(),
                     [](const TrajectoryPose& a, const TrajectoryPose& b) { return a.t_ns < b.t_ns; });
    t.poses.erase(std::unique(t.poses.begin(), t.poses.end(),
                              [](const TrajectoryPose& a, const TrajectoryPose& b) { return a.t_ns == b.t_ns; }),
                  t.poses.end());
    st.written = t.size();
    fs::create_directories(file.parent_path());
    WriteTrajectory(file, t, TrajectoryFormat::kEuroc);
    report.streams.push_back(st);
  };
  write_poses(odom_traj, odom_stamps, odom, mav0 / "odom0" / "data.csv", "mav0/odom0");
  write_poses(gt_traj, gt_stamps, gt, mav0 / "state_groundtruth_estimate0" / "data.csv",
              "mav0/state_groundtruth_estimate0");

  for (const ImportedStream& s : report.streams) {
    if (s.reordered > 0)
      report.warnings.push_back(s.topic + ": " + std::to_string(s.reordered) +
                                " messages recorded out of header-stamp order (sorted)");
    if (s.duplicates > 0)
      report.warnings.push_back(s.topic + ": " + std::to_string(s.duplicates) +
                                " repeated header stamps (the first kept)");
    if (s.gaps > 0) {
      std::ostringstream w;
      w << s.topic << ": " << s.gaps << " gaps longer than " << o.gap_factor
        << "x the median period (longest " << s.max_gap_s << " s)";
      report.warnings.push_back(w.str());
    }
    if (s.max_abs_header_minus_record_s > o.header_record_warn_s) {
      std::ostringstream w;
      w << s.topic << ": header stamps differ from the record times by up to "
        << s.max_abs_header_minus_record_s << " s (median " << s.median_header_minus_record_s
        << " s); the header stamps are used";
      report.warnings.push_back(w.str());
    }
  }

  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.mb_per_s =
      report.seconds > 0 ? static_cast<double>(report.read.bytes_read) / 1e6 / report.seconds : 0;
  nlohmann::json j;
  j["bag"] = bag_name;
  j["format"] = ToString(bag->format());
  j["truncated"] = report.truncated;
  j["bytes_read"] = report.read.bytes_read;
  j["file_bytes"] = report.read.file_bytes;
  j["seconds"] = report.seconds;
  j["mb_per_s"] = report.mb_per_s;
  j["body_frame"] = body;
  for (const ImportedStream& s : report.streams)
    j["streams"].push_back({{"topic", s.topic},
                            {"type", s.type},
                            {"output", s.output},
                            {"messages", s.messages},
                            {"written", s.written},
                            {"reordered", s.reordered},
                            {"duplicates", s.duplicates},
                            {"gaps", s.gaps},
                            {"max_gap_s", s.max_gap_s},
                            {"rate_hz", s.rate_hz},
                            {"median_header_minus_record_s", s.median_header_minus_record_s},
                            {"max_abs_header_minus_record_s", s.max_abs_header_minus_record_s}});
  j["skipped"] = report.skipped;
  j["warnings"] = report.warnings;
  WriteFileAtomic(staging / "import.json", j.dump(2) + "\n");
  if (report.truncated) {
    report.output = staging;
    return report;
  }
  if (fs::exists(out)) fs::remove_all(out);
  fs::rename(staging, out);
  report.output = out;
  return report;
}

std::string FormatImportReport(const BagImportReport& r) {
  std::ostringstream s;
  s << (r.truncated ? "partly imported" : "imported") << " " << ToString(r.format) << " bag into "
    << r.output.string() << " in " << r.seconds << " s (" << r.mb_per_s << " MB/s)\n";
  for (const ImportedStream& st : r.streams)
    s << "  " << st.output << " <- " << st.topic << " (" << st.type << "): " << st.written << " of "
      << st.messages << ", " << st.rate_hz << " Hz\n";
  if (!r.skipped.empty()) {
    s << "  skipped:";
    for (const std::string& k : r.skipped) s << " " << k;
    s << "\n";
  }
  for (const std::string& w : r.warnings) s << "warning: " << w << "\n";
  return s.str();
}

}  // namespace inspectmap
