// ROS 1 bags (rosbag_storage, sensor_msgs/PointCloud2 -> PCL with pcl_conversions).
#include <pcl_conversions/pcl_conversions.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include <cmath>
#include <mutex>
#include <set>

#include "common/error.h"
#include "perception/detail/impl.h"
#include "perception/point_cloud.h"

namespace footholds::perception {
namespace detail {
PointCloud cloudFromBlob(const std::string& path, const pcl::PCLPointCloud2& blob);
}

namespace {

[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw Error(ErrorKind::kInput, "cannot load '" + path + "': " + what);
}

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
    if (all.size() == 0) bad(path, "the bag holds no message");
    const ros::Time start = all.getBeginTime();
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    if (view.size() == 0) {
      std::set<std::string> topics;
      for (const rosbag::ConnectionInfo* c : all.getConnections()) topics.insert(c->topic);
      std::string list;
      for (const std::string& t : topics) list += (list.empty() ? "" : ", ") + t;
      bad(path, "no message on topic '" + topic + "' (the bag has: " + list + ")");
    }
    std::size_t i = 0;
    for (const rosbag::MessageInstance& m : view) {
      if (m.getDataType() != "sensor_msgs/PointCloud2")
        bad(path,
            "topic '" + topic + "' holds " + m.getDataType() + ", not sensor_msgs/PointCloud2");
      if (!fn(i++, (m.getTime() - start).toSec(), m)) break;
    }
  } catch (const rosbag::BagException& e) {
    bad(path, std::string("not a readable ROS bag: ") + e.what());
  } catch (const ros::Exception& e) {
    bad(path, std::string("not a readable ROS bag: ") + e.what());
  }
}

}  // namespace

bool bagSupport() { return true; }

std::vector<BagMessage> detail::listRos1Messages(const std::string& path, const std::string& topic) {
  std::vector<BagMessage> out;
  forEachMessage(path, topic, [&](std::size_t i, double t, const rosbag::MessageInstance& m) {
    const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
    out.push_back({i, t, msg ? static_cast<std::size_t>(msg->width) * msg->height : 0});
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
    const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
    if (!msg) bad(path, "message " + std::to_string(i) + " cannot be read as a PointCloud2");
    pcl::PCLPointCloud2 blob;
    pcl_conversions::toPCL(*msg, blob);
    in.cloud = detail::cloudFromBlob(path, blob);
    in.points = static_cast<std::size_t>(msg->width) * msg->height;
    in.bag_time = t;
    in.bag_message = i;
    in.frame_id = msg->header.frame_id;
    in.stamp = msg->header.stamp.toSec();
    found = true;
    return false;
  });
  if (!found) bad(path, "topic '" + q.topic + "' has no message " + std::to_string(want));
  in.path = path;
  in.format = "bag";
  return in;
}

}  // namespace footholds::perception
