// Trajectories from bags, as evo reads them: `BAG:/topic` for a topic of
// geometry_msgs PoseStamped, PoseWithCovarianceStamped or TransformStamped, or
// nav_msgs Odometry (each message's header stamp and pose), and `BAG:/tf:PARENT.CHILD`
// for the pose of CHILD in PARENT through the tf tree of /tf and /tf_static (at the
// stamps of the most frequent moving link on the path, the other links interpolated;
// static links constant). BAG is a .bag, .db3, .mcap file or a rosbag2 folder.
//
// LoadTrajectory takes either such a spec or a trajectory file (ReadTrajectory), so
// every command that reads a trajectory reads bags too.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "io/trajectory.h"

namespace inspectmap {

struct BagTrajectorySpec {
  std::filesystem::path bag;
  std::string topic;                      // "/groundtruth", "/tf"
  std::string parent_frame, child_frame;  // for tf only
};

// "FILE:/topic" or "FILE:/tf:parent.child" where FILE exists; nullopt for anything
// else (a plain trajectory file). Throws InputError for a tf spec without frames.
std::optional<BagTrajectorySpec> ParseBagTrajectorySpec(const std::string& text);

// The poses of the topic, sorted by header stamp (messages whose stamps repeat keep
// the first, with a warning in info). Throws InputError naming the bag and the topic
// when the topic is missing (listing the topics with a pose type), has another type,
// has no messages, or the tf frames are not connected.
Trajectory ReadBagTrajectory(const BagTrajectorySpec& spec, TrajectoryReadInfo* info = nullptr);

// A trajectory file or a bag spec.
Trajectory LoadTrajectory(const std::string& input, const TrajectoryReadOptions& options = {},
                          TrajectoryReadInfo* info = nullptr);

}  // namespace inspectmap
