#include "bag/bag_trajectory.h"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "bag/bag_reader.h"
#include "bag/ros_messages.h"
#include "geometry/interpolation.h"
#include "util/error.h"
#include "util/log.h"

namespace inspectmap {
namespace {

std::string PoseTopicList(const BagReader& bag) {
  std::string list;
  for (const BagTopic& t : bag.topics()) {
    if (!IsPoseType(t.type)) continue;
    list += (list.empty() ? "" : ", ") + t.name + " (" + t.type + ", " + std::to_string(t.count) +
            ")";
  }
  return list.empty() ? "none" : list;
}

struct Stamped {
  TimeNs t;
  SE3 pose;
};

// Keeps the first of each repeated stamp (after a stable sort); returns how many went.
size_t SortAndDropRepeats(std::vector<Stamped>* v) {
  std::stable_sort(v->begin(), v->end(), [](const Stamped& a, const Stamped& b) { return a.t < b.t; });
  const size_t before = v->size();
  v->erase(std::unique(v->begin(), v->end(),
                       [](const Stamped& a, const Stamped& b) { return a.t == b.t; }),
           v->end());
  return before - v->size();
}

// Pose of a link at t: interpolated inside its stamps, nullopt outside (static links:
// their one pose at any time).
std::optional<SE3> LinkAt(const std::vector<Stamped>& link, bool is_static, TimeNs t) {
  if (link.empty()) return std::nullopt;
  if (is_static) return link.back().pose;
  auto it = std::lower_bound(link.begin(), link.end(), t,
                             [](const Stamped& a, TimeNs x) { return a.t < x; });
  if (it == link.end()) return std::nullopt;
  if (it->t == t) return it->pose;
  if (it == link.begin()) return std::nullopt;
  const Stamped& b = *it;
  const Stamped& a = *(it - 1);
  const double s = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  return Interpolate(a.pose, b.pose, s);
}

Trajectory TfTrajectory(BagReader& bag, const BagTrajectorySpec& spec,
                        std::vector<std::string>* warnings) {
  std::vector<size_t> topics;
  for (size_t i = 0; i < bag.topics().size(); ++i) {
    const BagTopic& t = bag.topics()[i];
    if ((t.name == "/tf" || t.name == "/tf_static" || t.name == "tf" || t.name == "tf_static") &&
        IsPoseType(t.type))
      topics.push_back(i);
  }
  if (topics.empty())
    throw InputError(bag.path().string(), 0, "no /tf or /tf_static topic of tf2_msgs/TFMessage");
  // parent_from_child series per link, keyed by child (a tree: one parent per child).
  struct Link {
    std::string parent;
    bool is_static = false;
    std::vector<Stamped> poses;
  };
  std::map<std::string, Link> links;
  auto strip = [](std::string f) { return f.starts_with('/') ? f.substr(1) : f; };
  bag.Read(topics, [&](const BagMessage& m) {
    const BagTopic& topic = bag.topics()[m.topic];
    const bool is_static = topic.name.ends_with("tf_static");
    for (const RosStampedPose& p : DecodePoses(topic.type, topic.encoding, m.data)) {
      Link& l = links[strip(p.child_frame_id)];
      l.parent = strip(p.header.frame_id);
      l.is_static = l.is_static || is_static;
      l.poses.push_back({p.header.stamp_ns, p.pose});
    }
    return true;
  });
  for (auto& [child, l] : links) SortAndDropRepeats(&l.poses);
  // Paths to the root.
  const std::string parent = strip(spec.parent_frame), child = strip(spec.child_frame);
  auto chain = [&](std::string f) {
    std::vector<std::string> c{f};
    std::set<std::string> seen{f};
    while (links.count(f)) {
      f = links.at(f).parent;
      if (!seen.insert(f).second) break;  // a cycle: stop
      c.push_back(f);
    }
    return c;
  };
  const std::vector<std::string> up_child = chain(child), up_parent = chain(parent);
  std::string common;
  for (const std::string& f : up_child)
    if (std::find(up_parent.begin(), up_parent.end(), f) != up_parent.end()) {
      common = f;
      break;
    }
  if (common.empty()) {
    std::string frames;
    for (const auto& [c, l] : links) frames += (frames.empty() ? "" : ", ") + l.parent + "->" + c;
    throw InputError(bag.path().string(), 0,
                     "tf: frames '" + parent + "' and '" + child +
                         "' are not connected; links: " + (frames.empty() ? "none" : frames));
  }
  // Links from the common frame down to child, and down to parent.
  std::vector<std::string> down_child, down_parent;  // child frames of the links
  for (const std::string& f : up_child) {
    if (f == common) break;
    down_child.push_back(f);
  }
  for (const std::string& f : up_parent) {
    if (f == common) break;
    down_parent.push_back(f);
  }
  // Stamps: the most frequent moving link on the path.
  const std::vector<Stamped>* clock = nullptr;
  for (const auto* list : {&down_child, &down_parent})
    for (const std::string& f : *list) {
      const Link& l = links.at(f);
      if (!l.is_static && (!clock || l.poses.size() > clock->size())) clock = &l.poses;
    }
  std::vector<TimeNs> stamps;
  if (clock) {
    for (const Stamped& s : *clock) stamps.push_back(s.t);
  } else {
    stamps.push_back(links.at(down_child.empty() ? down_parent.front() : down_child.front())
                         .poses.back()
                         .t);
  }
  Trajectory traj;
  size_t skipped = 0;
  for (TimeNs t : stamps) {
    // common_from_child = product along the chain, likewise common_from_parent.
    auto compose = [&](const std::vector<std::string>& down) -> std::optional<SE3> {
      SE3 out;
      for (auto it = down.rbegin(); it != down.rend(); ++it) {
        const Link& l = links.at(*it);
        const std::optional<SE3> p = LinkAt(l.poses, l.is_static, t);
        if (!p) return std::nullopt;
        out = out * *p;
      }
      return out;
    };
    const std::optional<SE3> c = compose(down_child), p = compose(down_parent);
    if (!c || !p) {
      ++skipped;
      continue;
    }
    traj.poses.push_back({t, p->inverse() * *c, {}, {}, {}});
  }
  if (skipped > 0)
    warnings->push_back(bag.path().string() + ": tf " + parent + "->" + child + ": " +
                        std::to_string(skipped) +
                        " stamps outside another link's time range were skipped");
  return traj;
}

}  // namespace

std::optional<BagTrajectorySpec> ParseBagTrajectorySpec(const std::string& text) {
  for (size_t p = text.find(":/"); p != std::string::npos; p = text.find(":/", p + 1)) {
    const std::filesystem::path bag = text.substr(0, p);
    std::error_code ec;
    if (!std::filesystem::exists(bag, ec)) continue;
    BagTrajectorySpec spec;
    spec.bag = bag;
    spec.topic = text.substr(p + 1);
    const size_t colon = spec.topic.find(':');
    if (colon != std::string::npos) {
      const std::string frames = spec.topic.substr(colon + 1);
      spec.topic = spec.topic.substr(0, colon);
      const size_t dot = frames.find('.');
      if (dot == std::string::npos || dot == 0 || dot + 1 == frames.size())
        throw InputError("'" + text + "': a tf trajectory is BAG:/tf:PARENT.CHILD");
      spec.parent_frame = frames.substr(0, dot);
      spec.child_frame = frames.substr(dot + 1);
    }
    return spec;
  }
  return std::nullopt;
}

Trajectory ReadBagTrajectory(const BagTrajectorySpec& spec, TrajectoryReadInfo* info) {
  std::unique_ptr<BagReader> bag = BagReader::Open(spec.bag);
  const std::string where = spec.bag.string() + ":" + spec.topic;
  std::vector<std::string> warnings;
  Trajectory traj;
  std::string type;
  if (!spec.child_frame.empty()) {
    traj = TfTrajectory(*bag, spec, &warnings);
    type = "tf " + spec.parent_frame + "->" + spec.child_frame;
  } else {
    const int index = bag->FindTopic(spec.topic);
    if (index < 0)
      throw InputError(spec.bag.string(), 0,
                       "no topic " + spec.topic + "; topics with poses: " + PoseTopicList(*bag) +
                           (bag->note().empty() ? "" : " (" + bag->note() + ")"));
    const BagTopic& topic = bag->topics()[static_cast<size_t>(index)];
    type = topic.type;
    if (!IsPoseType(type) || type == "tf2_msgs/TFMessage" || type == "tf/tfMessage")
      throw InputError(spec.bag.string(), 0,
                       "topic " + topic.name + " is " + type +
                           (IsPoseType(type) ? "; read tf as BAG:/tf:PARENT.CHILD"
                                             : ", which has no pose; topics with poses: " +
                                                   PoseTopicList(*bag)));
    std::vector<Stamped> poses;
    size_t normalised = 0;
    bag->Read({static_cast<size_t>(index)}, [&](const BagMessage& m) {
      try {
        for (const RosStampedPose& p : DecodePoses(topic.type, topic.encoding, m.data)) {
          poses.push_back({p.header.stamp_ns, p.pose});
          normalised += p.quaternion_was_normalised;
        }
      } catch (const InputError& e) {
        throw InputError(spec.bag.string(), 0,
                         topic.name + " message " + std::to_string(poses.size() + 1) + ": " +
                             e.message());
      }
      return true;
    });
    const size_t dropped = SortAndDropRepeats(&poses);
    if (dropped > 0)
      warnings.push_back(where + ": " + std::to_string(dropped) +
                         " messages repeat an earlier header stamp: dropped, the first kept");
    if (normalised > 0)
      warnings.push_back(where + ": " + std::to_string(normalised) +
                         " quaternions were off unit length by more than 1e-3 (normalised)");
    for (const Stamped& s : poses) traj.poses.push_back({s.t, s.pose, {}, {}, {}});
  }
  if (traj.empty()) throw InputError(spec.bag.string(), 0, spec.topic + ": no poses");
  if (info) {
    info->format = TrajectoryFormat::kTum;
    info->time_unit = TimeUnit::kNanoseconds;
    info->producer = ToString(bag->format()) + " bag";
    info->description = type + " from " + where + ", header stamps, " +
                        std::to_string(traj.size()) + " poses";
    info->warnings = warnings;
    info->map_starts = {0};
  } else {
    for (const std::string& w : warnings) log::Warn(w);
  }
  return traj;
}

Trajectory LoadTrajectory(const std::string& input, const TrajectoryReadOptions& options,
                          TrajectoryReadInfo* info) {
  if (const auto spec = ParseBagTrajectorySpec(input)) return ReadBagTrajectory(*spec, info);
  return ReadTrajectory(input, options, info);
}

}  // namespace inspectmap
