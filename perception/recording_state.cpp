#include "perception/recording_state.h"

#include <console_bridge/console.h>
#include <geometry_msgs/TransformStamped.h>
#include <sys/stat.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include "common/error.h"
#include "common/recording.h"
#include "perception/detail/impl.h"

namespace footholds::perception {
namespace {

[[noreturn]] void bad(const LoadedInput& in, const std::string& what) {
  throw Error(ErrorKind::kInput, "cannot place '" + in.path + "' message " +
                                     std::to_string(in.bag_message.value_or(0)) + ": " + what);
}

Vec3 add(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 scale(const Vec3& a, double k) { return {k * a.x, k * a.y, k * a.z}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
/// tf2's messages span lines: one line for an error message.
std::string oneLineOf(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}
bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// A rigid transform: rotation (unit quaternion) then translation.
struct Pose {
  std::array<double, 4> q{0, 0, 0, 1};  // x, y, z, w
  Vec3 t;
  [[nodiscard]] Vec3 rotate(const Vec3& v) const {
    const Vec3 u{q[0], q[1], q[2]};
    const Vec3 w = scale(cross(u, v), 2.0);
    return add(add(v, scale(w, q[3])), cross(u, w));
  }
  [[nodiscard]] Vec3 apply(const Vec3& v) const { return add(rotate(v), t); }
};

Pose toPose(const geometry_msgs::TransformStamped& m) {
  Pose p;
  p.q = {m.transform.rotation.x, m.transform.rotation.y, m.transform.rotation.z,
         m.transform.rotation.w};
  p.t = {m.transform.translation.x, m.transform.translation.y, m.transform.translation.z};
  return p;
}

/// A stamp `dt` seconds from `ns` [ns since the epoch] (never before the epoch).
ros::Time rosTime(std::int64_t ns, double dt = 0.0) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(
      std::max<std::int64_t>(0, ns + static_cast<std::int64_t>(std::llround(dt * 1e9)))));
  return t;
}
double seconds(const ros2::Header& h) { return h.seconds(); }

/// The TF tree and odometry of one recording, built once per file (a run per message or a
/// batch asks for them again and again).
struct Tree {
  std::unique_ptr<tf2::BufferCore> tf;
  std::map<std::string, std::vector<ros2::Odometry>> odometry;  // by topic, by stamp
  std::mutex odom_mutex;
};

std::shared_ptr<Tree> buildTree(const std::string& path) {
  const detail::RecordedTransforms tfs =
      isRos1Bag(path) ? detail::ros1Transforms(path) : detail::ros2Transforms(path);
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& t : tfs.dynamic)
    lo = std::min(lo, seconds(t.header)), hi = std::max(hi, seconds(t.header));
  const double span = hi > lo ? std::min(hi - lo, 1e8) : 0.0;  // tf2 durations are 32-bit s
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);  // tf2's warnings
  auto tree = std::make_shared<Tree>();
  tree->tf = std::make_unique<tf2::BufferCore>(ros::Duration(span + 60.0));
  auto feed = [&](const ros2::TransformStamped& t, bool is_static) {
    if (t.header.sec < 0) return;
    geometry_msgs::TransformStamped m;
    m.header.stamp =
        ros::Time(static_cast<std::uint32_t>(t.header.sec), t.header.nanosec % 1000000000u);
    m.header.frame_id = t.header.frame_id;
    m.child_frame_id = t.child_frame_id;
    m.transform.translation.x = t.transform.translation[0];
    m.transform.translation.y = t.transform.translation[1];
    m.transform.translation.z = t.transform.translation[2];
    m.transform.rotation.x = t.transform.rotation[0];
    m.transform.rotation.y = t.transform.rotation[1];
    m.transform.rotation.z = t.transform.rotation[2];
    m.transform.rotation.w = t.transform.rotation[3];
    tree->tf->setTransform(m, "recording", is_static);  // invalid ones are refused by tf2
  };
  for (const auto& t : tfs.fixed) feed(t, true);
  for (const auto& t : tfs.dynamic) feed(t, false);
  return tree;
}

std::shared_ptr<Tree> treeOf(const std::string& path) {
  return detail::cachedPerFile<Tree>(path, [&] { return buildTree(path); });
}

const std::vector<ros2::Odometry>& odometryOf(Tree& tree, const std::string& path,
                                              const std::string& topic) {
  const std::lock_guard<std::mutex> lock(tree.odom_mutex);
  auto it = tree.odometry.find(topic);
  if (it == tree.odometry.end()) {
    std::vector<ros2::Odometry> v =
        isRos1Bag(path) ? detail::ros1Odometry(path, topic) : detail::ros2Odometry(path, topic);
    std::stable_sort(v.begin(), v.end(), [](const ros2::Odometry& a, const ros2::Odometry& b) {
      return seconds(a.header) < seconds(b.header);
    });
    it = tree.odometry.emplace(topic, std::move(v)).first;
  }
  return it->second;
}

}  // namespace

void RecordingFrames::validate() const {
  FOOTHOLDS_REQUIRE(!fixed_frame.empty() && !base_frame.empty(),
                    "--fixed-frame and --base-frame go together (recording.fixed_frame, "
                    "recording.base_frame)");
  FOOTHOLDS_REQUIRE(finite(com_offset), "--com-offset must be finite");
  for (double v : {com_offset.x, com_offset.y, com_offset.z})
    FOOTHOLDS_REQUIRE(
        std::fabs(v) <= 1e6,
        "--com-offset must be within +-1e6 m of the base frame (recording.com_offset)");
  FOOTHOLDS_REQUIRE(!(push_speed && push_velocity),
                    "give the push as --push-speed or as --vel, not both");
  FOOTHOLDS_REQUIRE(!push_speed || std::isfinite(*push_speed), "--push-speed must be finite");
  FOOTHOLDS_REQUIRE(!push_velocity || finite(*push_velocity), "--vel must be finite");
  FOOTHOLDS_REQUIRE(fuse >= 1 && fuse <= 1000, "--fuse must be in [1, 1000]");
}

namespace {

/// The TF tree of the message's recording, and the frames at the message's exact stamp.
struct AtStamp {
  const LoadedInput& in;
  const RecordingFrames& f;
  std::shared_ptr<Tree> tree;
  std::int64_t ns = 0;

  AtStamp(const LoadedInput& input, const RecordingFrames& frames) : in(input), f(frames) {
    if (!in.stamp || in.frame_id.empty())
      bad(in, "the cloud has no header stamp and frame_id to place it with");
    tree = treeOf(in.path);
    ns = in.stamp_ns.value_or(std::llround(*in.stamp * 1e9));
  }
  /// `frame`'s pose in the fixed frame at the stamp. @throws Error (input) naming both.
  [[nodiscard]] Pose pose(const std::string& frame) const {
    try {
      return toPose(tree->tf->lookupTransform(f.fixed_frame, frame, rosTime(ns)));
    } catch (const tf2::TransformException& e) {
      char when[64];
      std::snprintf(when, sizeof when, "%.6f", *in.stamp);
      bad(in, "no transform from '" + frame + "' to '" + f.fixed_frame + "' at stamp " + when +
                  " (" + oneLineOf(e.what()) + ")");
    }
  }
};

std::array<double, 7> poseArray(const Pose& p) {
  return {p.t.x, p.t.y, p.t.z, p.q[0], p.q[1], p.q[2], p.q[3]};
}

}  // namespace

std::array<double, 7> recordedCloudPose(const LoadedInput& in, const RecordingFrames& f) {
  return poseArray(AtStamp(in, f).pose(in.frame_id));
}

RecordedState recordedState(const LoadedInput& in, const RecordingFrames& f) {
  f.validate();
  const AtStamp at(in, f);
  const tf2::BufferCore& tf = *at.tree->tf;
  const double t = *in.stamp;
  const std::int64_t ns = at.ns;
  RecordedState s;
  s.cloud_pose = poseArray(at.pose(in.frame_id));
  const Pose base = at.pose(f.base_frame);
  s.base_position = base.t;
  s.base_rotation = base.q;
  s.com = base.apply(f.com_offset);
  const Vec3 x = base.rotate({1, 0, 0});
  const double hn = std::hypot(x.x, x.y);
  s.heading = hn > 1e-9 ? Vec3{x.x / hn, x.y / hn, 0.0} : Vec3{0, 0, 0};

  if (!f.odom_topic.empty()) {
    const std::vector<ros2::Odometry>& od = odometryOf(*at.tree, in.path, f.odom_topic);
    if (od.empty()) bad(in, "the odometry topic '" + f.odom_topic + "' holds no message");
    constexpr double kNear = 0.05;  // [s]
    if (t < seconds(od.front().header) - kNear || t > seconds(od.back().header) + kNear)
      bad(in, "no odometry on '" + f.odom_topic + "' within " + std::to_string(kNear).substr(0, 4) +
                  " s of the cloud's stamp");
    // Linear interpolation between the messages around the stamp.
    const auto hi =
        std::lower_bound(od.begin(), od.end(), t,
                         [](const ros2::Odometry& o, double v) { return seconds(o.header) < v; });
    const ros2::Odometry& b = hi == od.end() ? od.back() : *hi;
    const ros2::Odometry& a = hi == od.begin() ? od.front() : *std::prev(hi);
    const double ta = seconds(a.header), tb = seconds(b.header);
    const double w = tb > ta ? std::clamp((t - ta) / (tb - ta), 0.0, 1.0) : 0.0;
    auto lerp = [w](const std::array<double, 3>& p, const std::array<double, 3>& q) {
      return Vec3{p[0] + w * (q[0] - p[0]), p[1] + w * (q[1] - p[1]), p[2] + w * (q[2] - p[2])};
    };
    // A twist that is not finite names its message and field (not the --vel it becomes).
    for (const ros2::Odometry* o : {&a, &b})
      for (const auto& [field, v] : {std::make_pair("twist.linear", &o->linear),
                                     std::make_pair("twist.angular", &o->angular)})
        if (!std::isfinite((*v)[0]) || !std::isfinite((*v)[1]) || !std::isfinite((*v)[2]))
          bad(in, "the odometry message on '" + f.odom_topic + "' at " +
                      std::to_string(seconds(o->header)) + " s has a non-finite " + field);
    const Vec3 lin = lerp(a.linear, b.linear), ang = lerp(a.angular, b.angular);
    // The twist is in the child frame: rotate it into the fixed frame, and carry the CoM's
    // offset from the child frame's origin (v + w x r).
    Pose child;
    try {
      child = toPose(tf.lookupTransform(f.fixed_frame, a.child_frame_id, rosTime(ns)));
    } catch (const tf2::TransformException&) {
      if (a.header.frame_id != f.fixed_frame)
        bad(in, "the odometry's frame '" + a.child_frame_id +
                    "' is not in the TF tree, and its "
                    "pose is in '" +
                    a.header.frame_id + "', not '" + f.fixed_frame + "'");
      child.q = a.pose.rotation;
      child.t = {a.pose.translation[0], a.pose.translation[1], a.pose.translation[2]};
    }
    const Vec3 v = child.rotate(lin), omega = child.rotate(ang);
    s.recorded_velocity = add(v, cross(omega, sub(s.com, child.t)));
    s.velocity_source = "odometry";
  } else {
    // The CoM's motion: a central difference of the base's poses over +-h (one-sided at the
    // ends of the TF data).
    constexpr double h = 0.02;  // [s]
    auto comAt = [&](double dt) -> std::optional<Vec3> {
      try {
        return toPose(tf.lookupTransform(f.fixed_frame, f.base_frame, rosTime(ns, dt)))
            .apply(f.com_offset);
      } catch (const tf2::TransformException&) {
        return std::nullopt;
      }
    };
    const std::optional<Vec3> ahead = comAt(h), behind = comAt(-h);
    if (ahead && behind) {
      s.recorded_velocity = scale(sub(*ahead, *behind), 0.5 / h);
    } else if (ahead || behind) {
      s.recorded_velocity =
          ahead ? scale(sub(*ahead, s.com), 1.0 / h) : scale(sub(s.com, *behind), 1.0 / h);
    } else {
      bad(in, "the base frame '" + f.base_frame + "' has no pose within " +
                  std::to_string(h).substr(0, 4) + " s of the stamp to difference");
    }
    s.velocity_source = "tf";
  }
  if (f.push_speed) {
    if (hn <= 1e-9) bad(in, "the base's x axis is vertical: no heading for --push-speed");
    s.push = scale(s.heading, *f.push_speed);
  } else if (f.push_velocity) {
    s.push = *f.push_velocity;
  }
  s.velocity = add(s.recorded_velocity, s.push);
  return s;
}

}  // namespace footholds::perception
