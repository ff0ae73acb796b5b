// Test helper: writes a real ROS 1 bag with the rosbag C++ API.
//   write_test_bag OUT.bag TOPIC CLOUD.pcd [CLOUD.pcd ...]
// Each cloud becomes one sensor_msgs/PointCloud2 message on TOPIC, 0.5 s apart; a
// std_msgs/String message on /chatter is added too (a topic of another type).
//   write_test_bag --layout KIND OUT.bag TOPIC
// One PointCloud2 message of 10 points whose layout is hostile: row_step (2e9, 2 rows),
// zero_step (point_step 0, 65536 x 65536 points), zero_step_wide (point_step 0, width 4e9),
// far_offset (x at byte 1e9), short_data (fewer bytes than the points need), float64 and
// int32 (x, y, z of that type, the values real); plain is the same cloud with a valid layout.
//   write_test_bag --from-ros2 RECORDING OUT.bag [TF_UNTIL [LAST_RANGE]]
// The same recording as a ROS 1 bag: its PointCloud2, TFMessage and Odometry messages, each
// at its log time (the ROS 2 recording read with footholds' reader); with TF_UNTIL [s since
// the first message], no /tf message after that time; with LAST_RANGE [m], the last cloud
// keeps only its points within that range of its origin (a sensor that sees less). With
// FOOTHOLDS_NAN_TWIST=1 in the environment, every Odometry's twist.linear.x is NaN.
#include <nav_msgs/Odometry.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl_conversions/pcl_conversions.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "perception/ros2_msgs.h"
#include "perception/rosbag2.h"

namespace {

namespace ros2 = footholds::perception::ros2;

std_msgs::Header header(const ros2::Header& h) {
  std_msgs::Header o;
  o.stamp = ros::Time(static_cast<std::uint32_t>(h.sec), h.nanosec);
  o.frame_id = h.frame_id;
  return o;
}

int fromRos2(const char* in, const char* out, double tf_until, double last_range) {
  const ros2::Recording rec(in);
  std::size_t clouds = 0, seen = 0;
  for (const ros2::Entry& e : rec.entries())
    clouds += rec.topics()[e.topic].type == "sensor_msgs/msg/PointCloud2" ? 1 : 0;
  rosbag::Bag bag(out, rosbag::bagmode::Write);
  for (const ros2::Entry& e : rec.entries()) {
    const std::string& topic = rec.topics()[e.topic].name;
    if (topic == "/tf" && 1e-9 * static_cast<double>(e.log_time - rec.startTime()) > tf_until)
      continue;
    const std::string& type = rec.topics()[e.topic].type;
    const std::vector<std::uint8_t> b = rec.read(e);
    ros::Time at;
    at.fromNSec(e.log_time);
    if (type == "sensor_msgs/msg/PointCloud2") {
      ros2::PointCloud2 m = ros2::decodePointCloud2(b.data(), b.size());
      if (++seen == clouds && last_range < 1e300) {
        // x, y, z are the first three floats of each point (make_fixtures.js).
        std::vector<std::uint8_t> kept;
        for (std::size_t p = 0; p + m.point_step <= m.data.size(); p += m.point_step) {
          float xyz[3];
          std::memcpy(xyz, m.data.data() + p, sizeof xyz);
          if (std::sqrt(xyz[0] * xyz[0] + xyz[1] * xyz[1] + xyz[2] * xyz[2]) < last_range)
            kept.insert(kept.end(), m.data.begin() + static_cast<long>(p),
                        m.data.begin() + static_cast<long>(p + m.point_step));
        }
        m.data = kept;
        m.width = static_cast<std::uint32_t>(kept.size() / m.point_step);
        m.height = 1;
        m.row_step = m.width * m.point_step;
      }
      sensor_msgs::PointCloud2 o;
      o.header = header(m.header);
      o.height = m.height;
      o.width = m.width;
      for (const ros2::PointField& f : m.fields) {
        sensor_msgs::PointField pf;
        pf.name = f.name;
        pf.offset = f.offset;
        pf.datatype = f.datatype;
        pf.count = f.count;
        o.fields.push_back(pf);
      }
      o.is_bigendian = m.is_bigendian;
      o.point_step = m.point_step;
      o.row_step = m.row_step;
      o.data = m.data;
      o.is_dense = m.is_dense;
      bag.write(topic, at, o);
    } else if (type == "tf2_msgs/msg/TFMessage") {
      tf2_msgs::TFMessage o;
      for (const ros2::TransformStamped& t : ros2::decodeTfMessage(b.data(), b.size())) {
        geometry_msgs::TransformStamped g;
        g.header = header(t.header);
        g.child_frame_id = t.child_frame_id;
        g.transform.translation.x = t.transform.translation[0];
        g.transform.translation.y = t.transform.translation[1];
        g.transform.translation.z = t.transform.translation[2];
        g.transform.rotation.x = t.transform.rotation[0];
        g.transform.rotation.y = t.transform.rotation[1];
        g.transform.rotation.z = t.transform.rotation[2];
        g.transform.rotation.w = t.transform.rotation[3];
        o.transforms.push_back(g);
      }
      bag.write(topic, at, o);
    } else if (type == "nav_msgs/msg/Odometry") {
      const ros2::Odometry m = ros2::decodeOdometry(b.data(), b.size());
      nav_msgs::Odometry o;
      o.header = header(m.header);
      o.child_frame_id = m.child_frame_id;
      o.pose.pose.position.x = m.pose.translation[0];
      o.pose.pose.position.y = m.pose.translation[1];
      o.pose.pose.position.z = m.pose.translation[2];
      o.pose.pose.orientation.x = m.pose.rotation[0];
      o.pose.pose.orientation.y = m.pose.rotation[1];
      o.pose.pose.orientation.z = m.pose.rotation[2];
      o.pose.pose.orientation.w = m.pose.rotation[3];
      // FOOTHOLDS_NAN_TWIST=1: a hostile recording whose twists are not finite.
      o.twist.twist.linear.x = std::getenv("FOOTHOLDS_NAN_TWIST") ? std::nan("") : m.linear[0];
      o.twist.twist.linear.y = m.linear[1];
      o.twist.twist.linear.z = m.linear[2];
      o.twist.twist.angular.x = m.angular[0];
      o.twist.twist.angular.y = m.angular[1];
      o.twist.twist.angular.z = m.angular[2];
      bag.write(topic, at, o);
    }
  }
  bag.close();
  return 0;
}

int hostileLayout(const std::string& kind, const char* out, const char* topic) {
  sensor_msgs::PointCloud2 msg;
  std::uint8_t type = sensor_msgs::PointField::FLOAT32;
  std::uint32_t size = 4;
  if (kind == "float64") type = sensor_msgs::PointField::FLOAT64, size = 8;
  if (kind == "int32") type = sensor_msgs::PointField::INT32;
  for (const char* name : {"x", "y", "z"}) {
    sensor_msgs::PointField f;
    f.name = name;
    f.offset = static_cast<std::uint32_t>(size * msg.fields.size());
    f.datatype = type;
    f.count = 1;
    msg.fields.push_back(f);
  }
  msg.height = 1, msg.width = 10, msg.point_step = 3 * size;
  for (std::uint32_t i = 0; i < msg.width; ++i) {  // a row of points along x at z = 0.5
    const double xyz[3] = {0.1 * i, 0.0, 0.5};
    for (double v : xyz) {
      std::uint8_t b[8];
      if (size == 8) {
        std::memcpy(b, &v, 8);
      } else if (type == sensor_msgs::PointField::INT32) {
        const auto n = static_cast<std::int32_t>(v * 10);
        std::memcpy(b, &n, 4);
      } else {
        const auto f = static_cast<float>(v);
        std::memcpy(b, &f, 4);
      }
      msg.data.insert(msg.data.end(), b, b + size);
    }
  }
  msg.row_step = msg.width * msg.point_step;
  if (kind == "row_step") {
    msg.width = 5, msg.height = 2, msg.row_step = 2000000000u;
  } else if (kind == "zero_step") {
    msg.width = 65536, msg.height = 65536, msg.point_step = 0, msg.row_step = 0;
  } else if (kind == "zero_step_wide") {
    msg.width = 4000000000u, msg.point_step = 0, msg.row_step = 0;
  } else if (kind == "far_offset") {
    msg.fields[0].offset = 1000000000u;
  } else if (kind == "short_data") {
    msg.data.resize(msg.data.size() / 2);
  } else if (kind != "float64" && kind != "int32" && kind != "plain") {
    std::fprintf(stderr, "write_test_bag: unknown layout '%s'\n", kind.c_str());
    return 2;
  }
  msg.header.frame_id = "map";
  const ros::Time t(1700000000, 0);
  msg.header.stamp = t;
  rosbag::Bag bag(out, rosbag::bagmode::Write);
  bag.write(topic, t, msg);
  bag.close();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && std::strcmp(argv[1], "--layout") == 0) {
    try {
      return hostileLayout(argv[2], argv[3], argv[4]);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "write_test_bag: %s\n", e.what());
      return 1;
    }
  }
  if (argc >= 4 && argc <= 6 && std::strcmp(argv[1], "--from-ros2") == 0) {
    try {
      return fromRos2(argv[2], argv[3], argc >= 5 ? std::atof(argv[4]) : 1e300,
                      argc == 6 ? std::atof(argv[5]) : 1e300);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "write_test_bag: %s\n", e.what());
      return 1;
    }
  }
  if (argc < 4) {
    std::fprintf(stderr,
                 "usage: write_test_bag OUT.bag TOPIC CLOUD.pcd|--empty [CLOUD.pcd|--empty ...]\n");
    return 2;
  }
  try {
    rosbag::Bag bag(argv[1], rosbag::bagmode::Write);
    const ros::Time start(1700000000, 0);
    for (int i = 3; i < argc; ++i) {
      sensor_msgs::PointCloud2 msg;
      if (std::strcmp(argv[i], "--empty") == 0) {
        // A message with x, y, z and no point (PCL's own conversions index an empty cloud).
        for (const char* name : {"x", "y", "z"}) {
          sensor_msgs::PointField f;
          f.name = name;
          f.offset = static_cast<std::uint32_t>(4 * msg.fields.size());
          f.datatype = sensor_msgs::PointField::FLOAT32;
          f.count = 1;
          msg.fields.push_back(f);
        }
        msg.height = 1, msg.width = 0, msg.point_step = 12, msg.row_step = 0;
      } else {
        pcl::PointCloud<pcl::PointXYZ> cloud;
        if (pcl::io::loadPCDFile(argv[i], cloud) < 0) return 3;
        pcl::toROSMsg(cloud, msg);
      }
      msg.header.frame_id = "map";
      const ros::Time t = start + ros::Duration(0.5 * (i - 3));
      msg.header.stamp = t;
      bag.write(argv[2], t, msg);
    }
    std_msgs::String s;
    s.data = "hello";
    bag.write("/chatter", start, s);
    bag.close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "write_test_bag: %s\n", e.what());
    return 1;
  }
  return 0;
}
