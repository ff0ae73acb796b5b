// The ROS 2 messages footholds reads from a recording, decoded from their CDR serialization
// (the OMG's Common Data Representation, as ROS 2's middleware writes it: a 4-byte
// encapsulation header, then each field aligned to its size, at most 8, from the header's end).
// No third-party dependency: the decoders are small and fuzzed (tests/fuzz/fuzz_cdr.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace footholds::perception::ros2 {

/// std_msgs/msg/Header.
struct Header {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::string frame_id;
  [[nodiscard]] double seconds() const { return sec + 1e-9 * nanosec; }
};

/// sensor_msgs/msg/PointField.
struct PointField {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;  ///< 1..8: INT8, UINT8, INT16, UINT16, INT32, UINT32, FLOAT32, FLOAT64
  std::uint32_t count = 0;
};

/// sensor_msgs/msg/PointCloud2.
struct PointCloud2 {
  Header header;
  std::uint32_t height = 0, width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0, row_step = 0;
  std::vector<std::uint8_t> data;
  bool is_dense = false;
};

/// A rigid transform: translation, then rotation as the unit quaternion x, y, z, w.
struct Transform {
  std::array<double, 3> translation{0.0, 0.0, 0.0};
  std::array<double, 4> rotation{0.0, 0.0, 0.0, 1.0};
};

/// geometry_msgs/msg/TransformStamped: the pose of child_frame_id in header.frame_id.
struct TransformStamped {
  Header header;
  std::string child_frame_id;
  Transform transform;
};

/// nav_msgs/msg/Odometry (the covariances are read past, not kept).
struct Odometry {
  Header header;
  std::string child_frame_id;
  Transform pose;                                ///< child frame in header.frame_id
  std::array<double, 3> linear{0.0, 0.0, 0.0};   ///< twist, in child_frame_id [m/s]
  std::array<double, 3> angular{0.0, 0.0, 0.0};  ///< [rad/s]
};

/// Decoders of a message's CDR bytes. @throws Error (input) naming what is wrong: an unknown
/// encapsulation, a field running past the end, an absurd sequence length.
PointCloud2 decodePointCloud2(const std::uint8_t* data, std::size_t size);
/// A PointCloud2's width x height from the start of its bytes (its header and sizes), without
/// reading its fields or points.
std::size_t pointCloud2Points(const std::uint8_t* data, std::size_t size);
/// tf2_msgs/msg/TFMessage: its transforms.
std::vector<TransformStamped> decodeTfMessage(const std::uint8_t* data, std::size_t size);
Odometry decodeOdometry(const std::uint8_t* data, std::size_t size);

}  // namespace footholds::perception::ros2
