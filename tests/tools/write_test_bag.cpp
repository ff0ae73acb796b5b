// Test helper: writes a real ROS 1 bag with the rosbag C++ API.
//   write_test_bag OUT.bag TOPIC CLOUD.pcd [CLOUD.pcd ...]
// Each cloud becomes one sensor_msgs/PointCloud2 message on TOPIC, 0.5 s apart; a
// std_msgs/String message on /chatter is added too (a topic of another type).
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl_conversions/pcl_conversions.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: write_test_bag OUT.bag TOPIC CLOUD.pcd [CLOUD.pcd ...]\n");
    return 2;
  }
  try {
    rosbag::Bag bag(argv[1], rosbag::bagmode::Write);
    const ros::Time start(1700000000, 0);
    for (int i = 3; i < argc; ++i) {
      pcl::PointCloud<pcl::PointXYZ> cloud;
      if (pcl::io::loadPCDFile(argv[i], cloud) < 0) return 3;
      sensor_msgs::PointCloud2 msg;
      pcl::toROSMsg(cloud, msg);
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
