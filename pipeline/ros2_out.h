// The ROS 2 messages footholds writes (docs/INTERFACES.md, "MCAP output"), serialized as CDR
// by Debian's Fast CDR (eProsima's, the serializer of ROS 2's own middleware): little-endian,
// plain CDR, as rosbag2 records them. Each type's definition is the standard ROS 2 (Humble)
// message definition in the ros2msg form rosbag2 writes into an MCAP schema: the type's own
// fields, then each type it uses after a line of 80 '=' and "MSG: package/Type".
// Internal to footholds (not an installed header).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace footholds::pipeline::ros2out {

/// builtin_interfaces/msg/Time of a stamp in ns since the epoch.
struct Time {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  static Time fromNs(std::uint64_t ns) {
    return {static_cast<std::int32_t>(ns / 1000000000u),
            static_cast<std::uint32_t>(ns % 1000000000u)};
  }
};

struct Header {
  Time stamp;
  std::string frame_id;
};

struct Point {
  double x = 0.0, y = 0.0, z = 0.0;
};

struct Color {
  float r = 0.0f, g = 0.0f, b = 0.0f, a = 1.0f;
};

/// visualization_msgs/msg/Marker (the fields footholds sets; the texture, UV and mesh fields
/// are written empty).
struct Marker {
  enum Type : std::int32_t {
    kArrow = 0,
    kSphere = 2,
    kLineStrip = 4,
    kLineList = 5,
    kSphereList = 7,
    kTextViewFacing = 9,
  };
  enum Action : std::int32_t { kAdd = 0, kDelete = 2, kDeleteAll = 3 };
  Header header;
  std::string ns;
  std::int32_t id = 0, type = kSphere, action = kAdd;
  Point position;
  std::array<double, 4> orientation{0.0, 0.0, 0.0, 1.0};  ///< x, y, z, w
  Point scale{1.0, 1.0, 1.0};
  Color color;
  bool frame_locked = false;
  std::vector<Point> points;
  std::string text;
};

/// visualization_msgs/msg/MarkerArray.
std::vector<std::uint8_t> markerArray(const std::vector<Marker>& markers);

/// sensor_msgs/msg/PointCloud2 of xyz float32 points (one row, dense, little-endian).
std::vector<std::uint8_t> pointCloud2(const Header& header,
                                      const std::vector<std::array<float, 3>>& points);

/// grid_map_msgs/msg/GridMap (ROS 2). Each layer holds size_x * size_y cells in grid_map's
/// order: column-major, index (i, j) at data[j * size_x + i], i along x from the map's +x edge,
/// j along y from its +y edge (grid_map's cell (0, 0) is the corner of largest x and y).
struct GridMap {
  Header header;
  double resolution = 0.0;
  std::uint32_t size_x = 0, size_y = 0;  ///< cells along x, along y
  Point center;                          ///< the map's centre (its pose, no rotation)
  std::vector<std::string> layers;
  std::vector<std::vector<float>> data;  ///< one per layer
};
std::vector<std::uint8_t> gridMap(const GridMap& map);

/// geometry_msgs/msg/TransformStamped.
struct TransformStamped {
  Header header;
  std::string child_frame_id;
  std::array<double, 3> translation{0.0, 0.0, 0.0};
  std::array<double, 4> rotation{0.0, 0.0, 0.0, 1.0};  ///< x, y, z, w
};
/// tf2_msgs/msg/TFMessage.
std::vector<std::uint8_t> tfMessage(const std::vector<TransformStamped>& transforms);

/// The ros2msg definitions of the types above, by their names ("visualization_msgs/msg/
/// MarkerArray", "sensor_msgs/msg/PointCloud2", "grid_map_msgs/msg/GridMap",
/// "tf2_msgs/msg/TFMessage").
const std::string& definition(const std::string& type);

}  // namespace footholds::pipeline::ros2out
