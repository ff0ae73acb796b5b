// ROS 2 recordings as cloud inputs: a sensor_msgs/msg/PointCloud2 message of a topic, by
// index or time, decoded from CDR and converted as a ROS 1 bag's message is.
#include <pcl/PCLPointCloud2.h>
#include <sys/stat.h>

#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include "common/error.h"
#include "perception/detail/impl.h"
#include "perception/point_cloud.h"
#include "perception/ros2_msgs.h"
#include "perception/rosbag2.h"

namespace footholds::perception {
namespace {

using detail::badInput;

/// The recording, indexed once per file (detail::cachedPerFile).
std::shared_ptr<const ros2::Recording> openCached(const std::string& path) {
  return detail::cachedPerFile<const ros2::Recording>(
      path, [&] { return std::make_shared<const ros2::Recording>(path); });
}

/// The topic's messages, checked to be point clouds.
std::vector<ros2::Entry> cloudEntries(const ros2::Recording& rec, const std::string& path,
                                      const std::string& topic) {
  const ros2::Topic* t = nullptr;
  for (const ros2::Topic& x : rec.topics())
    if (x.name == topic) t = &x;
  if (!t) {
    if (rec.entries().empty()) badInput(path, "the recording holds no message");
    std::string list;
    for (const ros2::Topic& x : rec.topics()) list += (list.empty() ? "" : ", ") + x.name;
    badInput(path, "no message on topic '" + topic + "' (the recording has: " + list + ")");
  }
  if (t->type != "sensor_msgs/msg/PointCloud2" && t->type != "sensor_msgs/PointCloud2")
    badInput(path, "topic '" + topic + "' holds " +
                       (t->type.empty() ? "messages of no schema" : t->type) +
                       ", not sensor_msgs/msg/PointCloud2");
  if (t->encoding != "cdr")
    badInput(path, "topic '" + topic + "' is serialized as '" + t->encoding + "', not cdr");
  std::vector<ros2::Entry> es = rec.entries(topic);
  if (es.empty()) badInput(path, "no message on topic '" + topic + "'");
  return es;
}

double since(const ros2::Recording& rec, const ros2::Entry& e) {
  return 1e-9 * static_cast<double>(e.log_time - rec.startTime());
}

}  // namespace

namespace detail {

std::vector<BagMessage> listRos2Messages(const std::string& path, const std::string& topic) {
  const auto rec = openCached(path);
  std::vector<BagMessage> out;
  const std::vector<ros2::Entry> es = cloudEntries(*rec, path, topic);
  for (std::size_t i = 0; i < es.size(); ++i) {
    // The point count without reading the points: width x height from the message's first
    // bytes (its header; a frame_id longer than that leaves the count at 0).
    std::size_t points = 0;
    try {
      const std::vector<std::uint8_t> head = rec->read(es[i], 4096);
      points = ros2::pointCloud2Points(head.data(), head.size());
    } catch (const Error&) {
    }
    out.push_back({i, since(*rec, es[i]), points});
  }
  return out;
}

LoadedInput loadRos2(const std::string& path, const BagQuery& q) {
  if (q.topic.empty())
    throw Error(ErrorKind::kUsage, "reading the ROS 2 recording '" + path + "' needs --topic");
  const auto rec = openCached(path);
  const std::vector<ros2::Entry> es = cloudEntries(*rec, path, q.topic);
  std::size_t pick = q.message.value_or(0);
  if (!q.message && q.time) {  // the message nearest to the time
    double best = INFINITY;
    for (std::size_t i = 0; i < es.size(); ++i)
      if (std::fabs(since(*rec, es[i]) - *q.time) < best)
        best = std::fabs(since(*rec, es[i]) - *q.time), pick = i;
  }
  if (pick >= es.size())
    badInput(path, "topic '" + q.topic + "' has no message " + std::to_string(pick) + " (it has " +
                       std::to_string(es.size()) + ")");
  const std::vector<std::uint8_t> bytes = rec->read(es[pick]);
  ros2::PointCloud2 m;
  try {
    m = ros2::decodePointCloud2(bytes.data(), bytes.size());
  } catch (const Error& e) {
    badInput(path, "message " + std::to_string(pick) + " on '" + q.topic + "': " + e.what());
  }
  if (m.is_bigendian)
    badInput(path, "message " + std::to_string(pick) + " is big-endian (unsupported)");
  pcl::PCLPointCloud2 blob;
  blob.height = m.height;
  blob.width = m.width;
  blob.is_bigendian = 0;
  blob.point_step = m.point_step;
  blob.row_step = m.row_step;
  blob.is_dense = m.is_dense ? 1 : 0;
  for (const ros2::PointField& f : m.fields) {
    pcl::PCLPointField pf;
    pf.name = f.name;
    pf.offset = f.offset;
    pf.datatype = f.datatype;
    pf.count = f.count;
    blob.fields.push_back(pf);
  }
  blob.data = std::move(m.data);
  LoadedInput in;
  in.cloud = detail::cloudFromBlob(path, blob);
  in.points = static_cast<std::size_t>(m.width) * m.height;
  in.bag_time = since(*rec, es[pick]);
  in.bag_message = pick;
  in.frame_id = m.header.frame_id;
  in.stamp = m.header.seconds();
  in.stamp_ns = std::int64_t{m.header.sec} * 1000000000 + m.header.nanosec;
  in.path = path;
  in.format = rec->storage();
  return in;
}

RecordedTransforms ros2Transforms(const std::string& path) {
  const auto rec = openCached(path);
  RecordedTransforms out;
  for (const char* topic : {"/tf", "/tf_static"}) {
    for (const ros2::Entry& e : rec->entries(topic)) {
      const std::string& type = rec->topics()[e.topic].type;
      if (type != "tf2_msgs/msg/TFMessage")
        badInput(path, std::string("topic '") + topic + "' holds " + type +
                           ", not tf2_msgs/msg/TFMessage");
      const std::vector<std::uint8_t> b = rec->read(e);
      std::vector<ros2::TransformStamped> ts;
      try {
        ts = ros2::decodeTfMessage(b.data(), b.size());
      } catch (const Error& err) {
        badInput(path, std::string("a message on '") + topic + "': " + err.what());
      }
      auto& into = topic == std::string("/tf") ? out.dynamic : out.fixed;
      into.insert(into.end(), ts.begin(), ts.end());
    }
  }
  return out;
}

std::vector<ros2::Odometry> ros2Odometry(const std::string& path, const std::string& topic) {
  const auto rec = openCached(path);
  const std::vector<ros2::Entry> es = rec->entries(topic);
  if (es.empty()) badInput(path, "no message on the odometry topic '" + topic + "'");
  std::vector<ros2::Odometry> out;
  for (const ros2::Entry& e : es) {
    const std::string& type = rec->topics()[e.topic].type;
    if (type != "nav_msgs/msg/Odometry")
      badInput(path, "topic '" + topic + "' holds " + type + ", not nav_msgs/msg/Odometry");
    const std::vector<std::uint8_t> b = rec->read(e);
    try {
      out.push_back(ros2::decodeOdometry(b.data(), b.size()));
    } catch (const Error& err) {
      badInput(path, "a message on '" + topic + "': " + err.what());
    }
  }
  return out;
}

}  // namespace detail
}  // namespace footholds::perception
