#include "io/dataset_summary.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

namespace inspectmap {

namespace {

StreamSummary SummarizeStamps(std::string name, std::string kind, const std::vector<TimeNs>& t,
                              size_t missing) {
  StreamSummary s;
  s.name = std::move(name);
  s.kind = std::move(kind);
  s.count = t.size();
  s.missing = missing;
  s.dropped = missing;
  if (t.empty()) return s;
  s.first_ns = t.front();
  s.last_ns = t.back();
  if (t.size() < 2) return s;
  std::vector<TimeNs> dt(t.size() - 1);
  for (size_t i = 1; i < t.size(); ++i) dt[i - 1] = t[i] - t[i - 1];
  std::vector<TimeNs> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = static_cast<double>(sorted[sorted.size() / 2]);
  if (median <= 0) return s;
  s.rate_hz = 1e9 / median;
  for (TimeNs d : dt) {
    s.max_step_s = std::max(s.max_step_s, NsToSeconds(d));
    if (static_cast<double>(d) > 1.5 * median) {
      ++s.gaps;
      s.dropped += static_cast<size_t>(std::max(0.0, std::round(d / median) - 1.0));
    }
  }
  return s;
}

StreamSummary SummarizeImages(const ImageStream& stream, const std::string& kind) {
  std::vector<TimeNs> t;
  t.reserve(stream.records.size());
  for (const auto& r : stream.records) t.push_back(r.t_ns);
  return SummarizeStamps(stream.name, kind, t, stream.MissingCount());
}

}  // namespace

DatasetSummary Summarize(const Dataset& dataset, double rgbd_max_gap_s) {
  DatasetSummary s;
  s.root = dataset.root().string();
  s.type = dataset.type();
  for (const auto& cam : dataset.cameras()) s.streams.push_back(SummarizeImages(cam, "camera"));
  if (dataset.depth()) s.streams.push_back(SummarizeImages(*dataset.depth(), "depth"));
  if (!dataset.imu().empty()) {
    std::vector<TimeNs> t;
    for (const auto& m : dataset.imu()) t.push_back(m.t_ns);
    s.streams.push_back(SummarizeStamps("imu0", "imu", t, 0));
  }
  if (!dataset.wheel().empty()) {
    std::vector<TimeNs> t;
    for (const auto& m : dataset.wheel()) t.push_back(m.t_ns);
    s.streams.push_back(SummarizeStamps("wheel0", "wheel", t, 0));
  }
  s.start_ns = dataset.start_ns();
  s.end_ns = dataset.end_ns();
  if (dataset.depth() && !dataset.cameras().empty()) {
    s.rgbd_pairs = dataset.AssociateRgbd(rgbd_max_gap_s).size();
    s.rgbd_max_gap_s = rgbd_max_gap_s;
  }
  if (const auto& gt = dataset.ground_truth(); gt && !gt->empty()) {
    s.has_ground_truth = true;
    s.ground_truth_source = dataset.ground_truth_source();
    s.ground_truth_poses = gt->size();
    s.ground_truth_start_ns = gt->start_ns();
    s.ground_truth_end_ns = gt->end_ns();
    s.ground_truth_rate_hz =
        gt->size() > 1 ? (gt->size() - 1) / std::max(1e-9, gt->duration_s()) : 0.0;
    s.ground_truth_length_m = gt->path_length_m();
    // Coverage of the image span (or of the whole run if it has no images).
    TimeNs a = s.start_ns, b = s.end_ns;
    s.has_images = !dataset.cameras().empty() && !dataset.cameras()[0].records.empty();
    if (s.has_images) {
      a = dataset.cameras()[0].records.front().t_ns;
      b = dataset.cameras()[0].records.back().t_ns;
      for (const auto& r : dataset.cameras()[0].records)
        if (r.t_ns >= gt->start_ns() && r.t_ns <= gt->end_ns()) ++s.frames_with_ground_truth;
    }
    const TimeNs lo = std::max(a, gt->start_ns()), hi = std::min(b, gt->end_ns());
    s.ground_truth_coverage = b > a ? std::max<double>(0.0, static_cast<double>(hi - lo)) / (b - a)
                                    : (lo <= hi ? 1.0 : 0.0);
  }
  s.rig = dataset.rig().Summary();
  s.warnings = dataset.warnings();
  return s;
}

std::string FormatSummary(const DatasetSummary& s) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << "data set   " << s.root << "\n";
  out << "type       " << ToString(s.type) << "\n";
  out << "span       " << FormatSeconds(s.start_ns, 6) << " .. " << FormatSeconds(s.end_ns, 6)
      << " s  (" << NsToSeconds(s.end_ns - s.start_ns) << " s)\n\n";
  out << "stream     kind      count  missing   rate[Hz]  duration[s]  gaps  max step[s]  dropped\n";
  for (const auto& st : s.streams) {
    char line[256];
    std::snprintf(line, sizeof(line), "%-10s %-8s %6zu  %7zu  %9.2f  %11.3f  %4zu  %11.4f  %7zu\n",
                  st.name.c_str(), st.kind.c_str(), st.count, st.missing, st.rate_hz,
                  NsToSeconds(st.last_ns - st.first_ns), st.gaps, st.max_step_s, st.dropped);
    out << line;
  }
  if (s.rgbd_max_gap_s > 0)
    out << "\nRGB-D pairs " << s.rgbd_pairs << " (colour/depth within " << s.rgbd_max_gap_s
        << " s)\n";
  out << "\nground truth ";
  if (!s.has_ground_truth) {
    out << "none\n";
  } else {
    out << s.ground_truth_source << "\n  " << s.ground_truth_poses << " poses, "
        << FormatSeconds(s.ground_truth_start_ns, 6) << " .. " << FormatSeconds(s.ground_truth_end_ns, 6)
        << " s, " << s.ground_truth_rate_hz << " Hz, path " << s.ground_truth_length_m << " m\n"
        << "  covers " << 100.0 * s.ground_truth_coverage << " % of the "
        << (s.has_images ? "image span (" + std::to_string(s.frames_with_ground_truth) +
                               " frames inside)"
                         : std::string("sensor span"))
        << "\n";
  }
  out << "\ncalibration\n" << s.rig;
  if (!s.rig.empty() && s.rig.back() != '\n') out << "\n";
  if (!s.warnings.empty()) {
    out << "\nwarnings\n";
    for (const auto& w : s.warnings) out << "  " << w << "\n";
  }
  return out.str();
}

std::string FormatTrajectorySummary(const std::string& path, const Trajectory& t,
                                    const TrajectoryReadInfo& info) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << "trajectory " << path << "\n";
  out << "detected   " << info.description << "\n";
  if (!info.producer.empty()) out << "producer   " << info.producer << "\n";
  double max_step = 0.0;
  for (size_t i = 1; i < t.poses.size(); ++i)
    max_step = std::max(max_step, NsToSeconds(t.poses[i].t_ns - t.poses[i - 1].t_ns));
  out << "span       " << FormatSeconds(t.start_ns(), 6) << " .. " << FormatSeconds(t.end_ns(), 6)
      << " s  (" << t.duration_s() << " s)\n";
  out << "poses      " << t.size() << ", mean rate "
      << (t.size() > 1 ? (t.size() - 1) / std::max(1e-9, t.duration_s()) : 0.0)
      << " Hz, largest step " << max_step << " s\n";
  out << "path       " << t.path_length_m() << " m\n";
  return out.str();
}

std::string SummaryToJson(const DatasetSummary& s) {
  nlohmann::json j;
  j["root"] = s.root;
  j["type"] = ToString(s.type);
  j["start_s"] = NsToSeconds(s.start_ns);
  j["end_s"] = NsToSeconds(s.end_ns);
  j["duration_s"] = NsToSeconds(s.end_ns - s.start_ns);
  for (const auto& st : s.streams) {
    j["streams"].push_back({{"name", st.name},
                            {"kind", st.kind},
                            {"count", st.count},
                            {"missing", st.missing},
                            {"first_s", NsToSeconds(st.first_ns)},
                            {"last_s", NsToSeconds(st.last_ns)},
                            {"rate_hz", st.rate_hz},
                            {"gaps", st.gaps},
                            {"max_step_s", st.max_step_s},
                            {"dropped", st.dropped}});
  }
  if (s.rgbd_max_gap_s > 0) j["rgbd_pairs"] = s.rgbd_pairs;
  if (s.has_ground_truth) {
    j["ground_truth"] = {{"source", s.ground_truth_source},
                         {"poses", s.ground_truth_poses},
                         {"start_s", NsToSeconds(s.ground_truth_start_ns)},
                         {"end_s", NsToSeconds(s.ground_truth_end_ns)},
                         {"rate_hz", s.ground_truth_rate_hz},
                         {"length_m", s.ground_truth_length_m},
                         {"coverage", s.ground_truth_coverage},
                         {"frames_inside", s.frames_with_ground_truth}};
  }
  j["calibration"] = s.rig;
  j["warnings"] = s.warnings;
  return j.dump(2) + "\n";
}

}  // namespace inspectmap
