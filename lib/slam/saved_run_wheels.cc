// The wheels of a saved visual-wheel run (see saved_run_wheels.h).
#include "slam/saved_run_wheels.h"

#include <fstream>
#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "sensors/rectification.h"
#include "slam/slam_run.h"
#include "util/error.h"
#include "util/options.h"

namespace inspectmap::slam {

WheelBaTerms SavedRunWheels::Terms() {
  WheelBaTerms t;
  t.options = &options.wheel;
  t.camera_from_wheel = camera_from_wheel;
  t.nominal = nominal;
  t.calibration = &correction;
  t.estimate_calibration = false;
  return t;
}

std::optional<SavedRunWheels> LoadSavedRunWheels(const std::filesystem::path& run_dir, const Map& map,
                                                 std::string* why) {
  auto fail = [&](const std::string& reason) -> std::optional<SavedRunWheels> {
    if (why) *why = reason;
    return std::nullopt;
  };
  const auto sys = map.metadata.find("system");
  if (sys == map.metadata.end() || !IsWheelSystem(sys->second)) return fail("not a visual-wheel run");
  const auto ds_entry = map.metadata.find("dataset");
  if (ds_entry == map.metadata.end() || ds_entry->second.empty()) return fail("the map names no data set");
  SavedRunWheels w;
  w.options = SlamOptionsOfSystem(sys->second);
  try {
    if (std::filesystem::exists(run_dir / "config.yaml")) ReadOptionsFile(run_dir / "config.yaml", "slam", &w.options);
    // A relative data set path was relative to where the run was tracked: tried as it
    // is, then beside the run folder.
    std::filesystem::path ds_path = ds_entry->second;
    if (ds_path.is_relative() && !std::filesystem::exists(ds_path) &&
        std::filesystem::exists(run_dir.parent_path() / ds_path))
      ds_path = run_dir.parent_path() / ds_path;
    const std::unique_ptr<Dataset> ds = OpenDataset(ds_path);
    if (!ds->rig().wheel || ds->wheel().size() < 2) return fail(ds_entry->second + ": no wheel stream or calibration");
    if (ds->rig().cameras.empty()) return fail(ds_entry->second + ": no camera calibration");
    w.nominal = *ds->rig().wheel;
    w.samples = CleanWheelSamples(ds->wheel(), w.nominal, w.options.wheel.max_speed_rad_s).samples;
    SE3 T_bc = ds->rig().cameras[0].body_from_camera;
    if (sys->second == "wheel-stereo") {
      if (ds->rig().cameras.size() < 2) return fail(ds_entry->second + ": no right camera");
      const StereoRectification rect = RectifyStereo(ds->rig().cameras[0], ds->rig().cameras[1], 0.0);
      if (!rect.rectified) return fail(ds_entry->second + ": the stereo calibration cannot be rectified");
      T_bc = T_bc * rect.LeftFromRectifiedLeft();
    }
    w.camera_from_wheel = T_bc.inverse() * w.nominal.body_from_wheel;
    // The run's calibration estimate (summary.json), held in the BA.
    std::ifstream in(run_dir / "summary.json");
    if (in) {
      const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
      if (!j.is_discarded() && j.contains("wheel") && j["wheel"].value("used", false)) {
        const char* keys[] = {"radius_left_m", "radius_right_m", "baseline_m"};
        const double nominal[] = {w.nominal.radius_left_m, w.nominal.radius_right_m, w.nominal.baseline_m};
        for (int k = 0; k < 3; ++k) {
          const nlohmann::json& e = j["wheel"][keys[k]];
          if (e.is_object() && e.contains("estimate") && e["estimate"].is_number())
            w.correction[k] = e["estimate"].get<double>() - nominal[k];
        }
      }
    }
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return w;
}

int AttachWheelFactors(const SavedRunWheels& w, const std::vector<int64_t>& keyframes, WorkingMap* map) {
  int added = 0;
  for (size_t i = 1; i < keyframes.size(); ++i) {
    auto prev = map->keyframes.find(keyframes[i - 1]);
    auto kf = map->keyframes.find(keyframes[i]);
    if (prev == map->keyframes.end() || kf == map->keyframes.end() || kf->second.wheel) continue;
    std::optional<PreintegratedWheel> pim = IntegrateWheelSpan(w.samples, w.nominal, w.options.wheel.preintegration,
                                                               prev->second.t_ns, kf->second.t_ns, w.correction);
    if (!pim) continue;
    kf->second.wheel = std::move(pim);
    kf->second.wheel_previous = prev->first;
    kf->second.wheel_slip = false;
    ++added;
  }
  return added;
}

}  // namespace inspectmap::slam
