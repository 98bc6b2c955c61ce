#include "room_map.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "sensors/camera.h"
#include "sim/render.h"
#include "sim/world.h"
#include "util/error.h"

namespace inspectmap::test {

double DistanceToRoomWalls(const RoomSpec& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - s.center;
  const Eigen::Vector3d half = 0.5 * s.size;
  double best = 1e300;
  for (int i = 0; i < 3; ++i) best = std::min(best, std::abs(half[i] - std::abs(d[i])));
  return best;
}

Map MakeRoomMap(const std::filesystem::path& dir, const RoomSpec& s) {
  std::ostringstream yaml;
  yaml << "primitives:\n  - {type: box, center: [" << s.center.x() << ", " << s.center.y() << ", "
       << s.center.z() << "], size: [" << s.size.x() << ", " << s.size.y() << ", " << s.size.z()
       << "], texture: {type: bricks}}\n";
  sim::World world = sim::ParseWorld(yaml.str(), "room");
  world.Build();
  const auto camera = MakeCameraModel(CameraModelType::kPinhole, s.width, s.height, s.f, s.f,
                                      0.5 * (s.width - 1), 0.5 * (s.height - 1));
  sim::RenderOptions ro;
  ro.pattern = "grid";
  ro.supersampling = 1;
  ro.vignetting = 0;
  ro.exposure_amplitude = 0;
  const sim::CameraRays rays = sim::MakeCameraRays(*camera, ro);

  Map map;
  MapCamera cam;
  cam.id = 3;
  cam.model = "pinhole";
  cam.width = s.width;
  cam.height = s.height;
  cam.fx = cam.fy = s.f;
  cam.cx = camera->cx();
  cam.cy = camera->cy();
  map.cameras.push_back(cam);
  map.metadata["dataset"] = dir.string();

  std::filesystem::create_directories(dir);
  std::vector<SE3> world_from_cam;
  std::vector<std::vector<float>> depths;
  for (int k = 0; k < s.keyframes; ++k) {
    // Camera on the circle at angle phi, looking towards the centre turned by the offset.
    const double phi = 2 * M_PI * k / s.keyframes;
    const double yaw = phi + M_PI + s.yaw_offset_rad;
    const Eigen::Vector3d forward(std::cos(yaw) * std::cos(s.pitch_down_rad),
                                  std::sin(yaw) * std::cos(s.pitch_down_rad),
                                  -std::sin(s.pitch_down_rad));
    Eigen::Matrix3d r;
    r.col(2) = forward;
    r.col(0) = forward.cross(Eigen::Vector3d::UnitZ()).normalized();  // right, horizontal
    r.col(1) = r.col(2).cross(r.col(0));                              // down
    const Eigen::Vector3d c = s.center + Eigen::Vector3d(s.circle_radius_m * std::cos(phi),
                                                         s.circle_radius_m * std::sin(phi),
                                                         s.camera_height_m - s.center.z());
    const SE3 pose(SO3(r), c);
    sim::Frame frame;
    sim::RenderFrame(world, rays, pose, 1.0, ro, /*noise=*/false, k, /*want_depth=*/true, &frame);
    cv::Mat rgb(s.height, s.width, CV_8UC3, frame.rgb.data());
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::Mat depth16(s.height, s.width, CV_16UC1);
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        const double z = frame.depth_m[static_cast<size_t>(y) * s.width + x];
        depth16.at<uint16_t>(y, x) =
            static_cast<uint16_t>(std::clamp(std::lround(z * 5000.0), 0L, 65535L));
      }
    char name[64];
    std::snprintf(name, sizeof(name), "rgb/%03d.png", k);
    const std::string rgb_name = name;
    std::snprintf(name, sizeof(name), "depth/%03d.png", k);
    const std::string depth_name = name;
    std::filesystem::create_directories(dir / "rgb");
    std::filesystem::create_directories(dir / "depth");
    if (!cv::imwrite((dir / rgb_name).string(), bgr) ||
        !cv::imwrite((dir / depth_name).string(), depth16))
      throw RuntimeError("cannot write test images in " + dir.string());
    MapKeyframe kf;
    kf.id = 100 + k;
    kf.t_ns = 1'000'000'000LL * k;
    kf.camera_id = cam.id;
    kf.T_world_cam = s.frame_from_world * pose;
    kf.image_path = rgb_name;  // relative to metadata "dataset"
    kf.depth_path = depth_name;
    kf.depth_scale = 5000;
    map.keyframes.push_back(kf);
    world_from_cam.push_back(pose);
    depths.push_back(frame.depth_m);
    // Colour of the sampled pixels for the points.
  }

  // Map points: sampled pixels of each keyframe, observed in every keyframe whose depth
  // agrees at the projection (not occluded, in view).
  int64_t next_id = 1;
  const double off = s.keypoint_offset_px;
  for (int k = 0; k < s.keyframes; ++k) {
    const cv::Mat bgr = cv::imread((dir / map.keyframes[k].image_path).string(), cv::IMREAD_COLOR);
    for (int y = s.point_step_px / 2; y < s.height; y += s.point_step_px)
      for (int x = s.point_step_px / 2; x < s.width; x += s.point_step_px) {
        const double z = depths[k][static_cast<size_t>(y) * s.width + x];
        if (!(z > 0)) continue;
        const Eigen::Vector3d pw =
            world_from_cam[k] * (camera->Unproject(Eigen::Vector2d(x, y)) * z);
        MapPoint p;
        p.id = next_id++;
        p.position = s.frame_from_world * pw;
        const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
        p.rgb = {c[2], c[1], c[0]};
        for (int j = 0; j < 32; ++j) p.descriptor[j] = static_cast<uint8_t>(p.id * 31 + j);
        double err_sum = 0;
        for (int o = 0; o < s.keyframes; ++o) {
          const Eigen::Vector3d pc = world_from_cam[o].inverse() * pw;
          Eigen::Vector2d uv;
          if (pc.z() < 0.05 || !camera->Project(pc, &uv) || !camera->InImage(uv, 1.0)) continue;
          const int ux = static_cast<int>(std::lround(uv.x())),
                    uy = static_cast<int>(std::lround(uv.y()));
          const double zd = depths[o][static_cast<size_t>(uy) * s.width + ux];
          if (!(zd > 0) || std::abs(zd - pc.z()) > 0.02 * pc.z()) continue;
          MapKeyframe& kf = map.keyframes[o];
          MapKeypoint kp;
          // A known displacement: alternating signs so the mean error is |off| * sqrt(2).
          const double sx = ((p.id + o) % 2) ? off : -off;
          const double sy = ((p.id + 2 * o) % 3) ? off : -off;
          kp.u = static_cast<float>(uv.x() + sx);
          kp.v = static_cast<float>(uv.y() + sy);
          kp.depth_m = static_cast<float>(pc.z());
          kp.octave = static_cast<int>(p.id % 4);
          kp.point_id = p.id;
          kf.keypoints.push_back(kp);
          p.observations.push_back({kf.id, static_cast<int32_t>(kf.keypoints.size() - 1)});
          err_sum += Eigen::Vector2d(kp.u - uv.x(), kp.v - uv.y()).norm();
        }
        if (p.observations.empty()) continue;  // cannot happen for its own keyframe
        p.error_px = err_sum / p.observations.size();
        map.points.push_back(p);
      }
    // A keypoint without a map point in each keyframe (COLMAP POINT3D_ID -1).
    MapKeypoint lone;
    lone.u = 3.0f;
    lone.v = 4.0f;
    map.keyframes[k].keypoints.push_back(lone);
  }
  // Two map lines: a vertical room corner and a floor edge.
  const Eigen::Vector3d h = 0.5 * s.size;
  map.lines.push_back({1, s.frame_from_world * (s.center + Eigen::Vector3d(h.x(), h.y(), -h.z())),
                       s.frame_from_world * (s.center + Eigen::Vector3d(h.x(), h.y(), h.z()))});
  map.lines.push_back({2, s.frame_from_world * (s.center + Eigen::Vector3d(-h.x(), -h.y(), -h.z())),
                       s.frame_from_world * (s.center + Eigen::Vector3d(h.x(), -h.y(), -h.z()))});
  map.Validate();
  return map;
}

}  // namespace inspectmap::test
