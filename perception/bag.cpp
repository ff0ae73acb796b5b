// ROS 1 bags (rosbag_storage, sensor_msgs/PointCloud2 -> PCL with pcl_conversions).
#include <nav_msgs/Odometry.h>
#include <pcl_conversions/pcl_conversions.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <cstdint>
#include <mutex>
#include <set>
#include <vector>

#include "common/error.h"
#include "perception/detail/impl.h"
#include "perception/point_cloud.h"

namespace footholds::perception {
namespace {

using detail::badInput;

/// rosbag is not thread-safe when opening and closing bags (its encryptor plugins are loaded
/// and unloaded through a shared class loader): batch workers take turns. One mutex for every
/// use (a function-local static in the template below would be one per instantiation).
std::mutex bag_mutex;

/// Opens the bag and calls fn(index, seconds since the bag's start, message) for the
/// topic's messages in time order; fn returns false to stop.
template <typename Fn>
void forEachMessage(const std::string& path, const std::string& topic, Fn&& fn) {
  const std::lock_guard<std::mutex> lock(bag_mutex);
  try {
    rosbag::Bag bag;
    bag.open(path, rosbag::bagmode::Read);
    rosbag::View all(bag);
    if (all.size() == 0) badInput(path, "the bag holds no message");
    const ros::Time start = all.getBeginTime();
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    if (view.size() == 0) {
      std::set<std::string> topics;
      for (const rosbag::ConnectionInfo* c : all.getConnections()) topics.insert(c->topic);
      std::string list;
      for (const std::string& t : topics) list += (list.empty() ? "" : ", ") + t;
      badInput(path, "no message on topic '" + topic + "' (the bag has: " + list + ")");
    }
    std::size_t i = 0;
    for (const rosbag::MessageInstance& m : view) {
      if (m.getDataType() != "sensor_msgs/PointCloud2")
        badInput(path, "topic '" + topic + "' holds " + m.getDataType() +
                           ", not sensor_msgs/PointCloud2");
      if (!fn(i++, (m.getTime() - start).toSec(), m)) break;
    }
  } catch (const rosbag::BagException& e) {
    badInput(path, std::string("not a readable ROS bag: ") + e.what());
  } catch (const ros::Exception& e) {
    badInput(path, std::string("not a readable ROS bag: ") + e.what());
  }
}

}  // namespace

bool bagSupport() { return true; }

namespace {

/// Walks a serialized sensor_msgs/PointCloud2 (ROS 1: little-endian, uint32 lengths before
/// strings and arrays) and refuses it when a length runs past its bytes; returns its points
/// (width x height).
std::size_t checkSerializedCloud(const std::string& path, const std::string& what,
                                 const std::uint8_t* b, std::size_t n) {
  std::size_t at = 0;
  auto fail = [&](const char* field) {
    badInput(path, what + " is not a valid sensor_msgs/PointCloud2: its " + field +
                       " runs past its " + std::to_string(n) + " bytes");
  };
  auto skip = [&](std::size_t k, const char* field) {
    if (k > n - at) fail(field);
    at += k;
  };
  auto u32 = [&](const char* field) {
    skip(4, field);
    return static_cast<std::uint32_t>(b[at - 4]) | static_cast<std::uint32_t>(b[at - 3]) << 8 |
           static_cast<std::uint32_t>(b[at - 2]) << 16 |
           static_cast<std::uint32_t>(b[at - 1]) << 24;
  };
  skip(12, "header");  // seq, stamp
  skip(u32("frame_id"), "frame_id");
  const std::size_t height = u32("height");
  const std::size_t points = height * u32("width");
  const std::uint32_t fields = u32("fields");
  if (fields > (n - at) / 13) fail("fields");  // a field takes 13 bytes at least
  for (std::uint32_t i = 0; i < fields; ++i) {
    skip(u32("field name"), "field name");
    skip(9, "field");
  }
  skip(9, "point and row steps");  // is_bigendian, point_step, row_step
  skip(u32("data"), "data");
  skip(1, "is_dense");
  return points;
}

}  // namespace

PointCloud detail::decodeRos1Cloud(const std::string& path, const std::string& what,
                                   const std::uint8_t* bytes, std::size_t size,
                                   Ros1CloudHeader* header) {
  checkSerializedCloud(path, what, bytes, size);
  sensor_msgs::PointCloud2 msg;
  try {
    ros::serialization::IStream in(const_cast<std::uint8_t*>(bytes),
                                   static_cast<std::uint32_t>(size));
    ros::serialization::deserialize(in, msg);
  } catch (const ros::Exception& e) {
    badInput(path, what + " cannot be read as a PointCloud2: " + e.what());
  }
  if (header) {
    header->frame_id = msg.header.frame_id;
    header->sec = msg.header.stamp.sec;
    header->nsec = msg.header.stamp.nsec;
    header->points = static_cast<std::size_t>(msg.width) * msg.height;
  }
  pcl::PCLPointCloud2 blob;
  pcl_conversions::toPCL(msg, blob);
  return detail::cloudFromBlob(path, blob);
}

namespace {

/// A message's serialized bytes (rosbag's instantiate would deserialize them unchecked).
std::vector<std::uint8_t> messageBytes(const rosbag::MessageInstance& m) {
  std::vector<std::uint8_t> bytes(m.size());
  ros::serialization::OStream out(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  m.write(out);
  return bytes;
}

}  // namespace

std::vector<BagMessage> detail::listRos1Messages(const std::string& path,
                                                 const std::string& topic) {
  std::vector<BagMessage> out;
  forEachMessage(path, topic, [&](std::size_t i, double t, const rosbag::MessageInstance& m) {
    // The points as the message declares them; 0 for one that cannot be read (its run says
    // why).
    const std::vector<std::uint8_t> b = messageBytes(m);
    std::size_t points = 0;
    try {
      points = checkSerializedCloud(path, "message " + std::to_string(i), b.data(), b.size());
    } catch (const Error&) {
    }
    out.push_back({i, t, points});
    return true;
  });
  return out;
}

LoadedInput loadBag(const std::string& path, const BagQuery& q) {
  if (q.topic.empty()) {
    throw Error(ErrorKind::kUsage, "reading the ROS bag '" + path + "' needs --topic");
  }
  std::optional<std::size_t> pick = q.message;
  if (!pick && q.time) {  // the message nearest to the time
    double best = INFINITY;
    forEachMessage(path, q.topic, [&](std::size_t i, double t, const rosbag::MessageInstance&) {
      if (std::fabs(t - *q.time) < best) best = std::fabs(t - *q.time), pick = i;
      return true;
    });
  }
  const std::size_t want = pick.value_or(0);
  LoadedInput in;
  bool found = false;
  forEachMessage(path, q.topic, [&](std::size_t i, double t, const rosbag::MessageInstance& m) {
    if (i != want) return true;
    const std::vector<std::uint8_t> bytes = messageBytes(m);
    detail::Ros1CloudHeader h;
    in.cloud = detail::decodeRos1Cloud(path, "message " + std::to_string(i), bytes.data(),
                                       bytes.size(), &h);
    in.points = h.points;
    in.bag_time = t;
    in.bag_message = i;
    in.frame_id = h.frame_id;
    const ros::Time stamp(h.sec, h.nsec);
    in.stamp = stamp.toSec();
    in.stamp_ns = static_cast<std::int64_t>(stamp.toNSec());
    found = true;
    return false;
  });
  if (!found) badInput(path, "topic '" + q.topic + "' has no message " + std::to_string(want));
  in.path = path;
  in.format = "bag";
  return in;
}

namespace {

ros2::Header header(const std_msgs::Header& h) {
  ros2::Header o;
  o.sec = static_cast<std::int32_t>(h.stamp.sec);
  o.nanosec = h.stamp.nsec;
  o.frame_id = h.frame_id;
  return o;
}

/// The messages of the topics, instantiated as M (a topic of another type is an error).
template <typename M, typename Fn>
void forEachTyped(const std::string& path, const std::vector<std::string>& topics, bool required,
                  Fn&& fn) {
  const std::lock_guard<std::mutex> lock(bag_mutex);
  try {
    rosbag::Bag bag;
    bag.open(path, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery(topics));
    if (required && view.size() == 0)
      badInput(path, "no message on the topic '" + topics.front() + "'");
    for (const rosbag::MessageInstance& m : view) {
      const auto msg = m.instantiate<M>();
      if (!msg)
        badInput(path, "topic '" + m.getTopic() + "' holds " + m.getDataType() + ", not " +
                           ros::message_traits::DataType<M>::value());
      fn(m.getTopic(), *msg);
    }
  } catch (const rosbag::BagException& e) {
    badInput(path, std::string("not a readable ROS bag: ") + e.what());
  } catch (const ros::Exception& e) {
    badInput(path, std::string("not a readable ROS bag: ") + e.what());
  }
}

}  // namespace

detail::RecordedTransforms detail::ros1Transforms(const std::string& path) {
  RecordedTransforms out;
  forEachTyped<tf2_msgs::TFMessage>(
      path, {"/tf", "/tf_static"}, false,
      [&](const std::string& topic, const tf2_msgs::TFMessage& m) {
        for (const geometry_msgs::TransformStamped& t : m.transforms) {
          ros2::TransformStamped o;
          o.header = header(t.header);
          o.child_frame_id = t.child_frame_id;
          o.transform.translation = {t.transform.translation.x, t.transform.translation.y,
                                     t.transform.translation.z};
          o.transform.rotation = {t.transform.rotation.x, t.transform.rotation.y,
                                  t.transform.rotation.z, t.transform.rotation.w};
          (topic == "/tf_static" ? out.fixed : out.dynamic).push_back(o);
        }
      });
  return out;
}

std::vector<ros2::Odometry> detail::ros1Odometry(const std::string& path,
                                                 const std::string& topic) {
  std::vector<ros2::Odometry> out;
  forEachTyped<nav_msgs::Odometry>(
      path, {topic}, true, [&](const std::string&, const nav_msgs::Odometry& m) {
        ros2::Odometry o;
        o.header = header(m.header);
        o.child_frame_id = m.child_frame_id;
        const auto& p = m.pose.pose;
        o.pose.translation = {p.position.x, p.position.y, p.position.z};
        o.pose.rotation = {p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w};
        const auto& v = m.twist.twist;
        o.linear = {v.linear.x, v.linear.y, v.linear.z};
        o.angular = {v.angular.x, v.angular.y, v.angular.z};
        out.push_back(o);
      });
  return out;
}

}  // namespace footholds::perception
