// The robot's own state from a recording (ROS 1 bag or ROS 2 recording): each cloud into the
// fixed frame with the TF tree at its stamp, the CoM from the base frame's pose, its velocity
// from odometry or from the base frame's motion. The TF tree is Debian's tf2 BufferCore, fed
// with the recording's /tf and /tf_static messages; plain types here, tf2 in the .cpp.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "perception/point_cloud.h"
#include "perception/push_plane.h"

namespace footholds::perception {

/// Which frames and topics of the recording give the robot's state.
struct RecordingFrames {
  std::string fixed_frame;  ///< the world of the run, e.g. "odom" or "map"
  std::string base_frame;   ///< the robot's base, e.g. "base_link"
  Vec3 com_offset;          ///< the CoM in the base frame [m]
  /// A nav_msgs/Odometry topic for the velocity; empty: the base frame's poses differenced.
  std::string odom_topic;
  /// The push, added to the recorded velocity: a speed along the base's heading [m/s], or a
  /// velocity in the fixed frame [m/s] (at most one).
  std::optional<double> push_speed;
  std::optional<Vec3> push_velocity;
  /// The map of a message fuses the last `fuse` clouds of its topic (1: its own only).
  int fuse = 1;

  [[nodiscard]] bool given() const { return !fixed_frame.empty() || !base_frame.empty(); }
  /// @throws Error (usage): one frame without the other, a non-finite offset or push, both pushes.
  void validate() const;
};

/// The state at one cloud message, in the fixed frame.
struct RecordedState {
  std::array<double, 7> cloud_pose{};  ///< the cloud's frame: x, y, z, qx, qy, qz, qw
  Vec3 base_position;
  std::array<double, 4> base_rotation{0, 0, 0, 1};  ///< qx, qy, qz, qw
  Vec3 heading;                                     ///< the base's x axis made horizontal, unit
  Vec3 com;                                         ///< the base's pose applied to the offset
  Vec3 recorded_velocity;                           ///< the CoM's velocity in the recording
  Vec3 push;                                        ///< added to it
  Vec3 velocity;                                    ///< recorded_velocity + push
  std::string velocity_source;                      ///< "odometry" or "tf"
};

/// The state at the cloud message `in` (loaded from a recording: its frame_id and stamp).
/// @throws Error (input) naming what is missing for that message: no transform between the
/// frames at its stamp, no odometry near it, a cloud without a stamp or frame.
RecordedState recordedState(const LoadedInput& in, const RecordingFrames& frames);

/// Only the cloud's pose in the fixed frame (x, y, z, qx, qy, qz, qw). @throws as above.
std::array<double, 7> recordedCloudPose(const LoadedInput& in, const RecordingFrames& frames);

}  // namespace footholds::perception
