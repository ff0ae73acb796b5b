#include "pipeline/ros2_out.h"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <map>

#include "common/error.h"

namespace footholds::pipeline::ros2out {
namespace {

namespace fcdr = eprosima::fastcdr;

/// One message's CDR bytes: the encapsulation (plain CDR, little-endian), then the fields,
/// each aligned to its size from the encapsulation's end (Fast CDR does the alignment).
class Out {
 public:
  Out() : cdr_(buf_, fcdr::Cdr::LITTLE_ENDIANNESS, fcdr::Cdr::DDS_CDR) {
    cdr_.serialize_encapsulation();
  }
  fcdr::Cdr& operator()() { return cdr_; }
  std::vector<std::uint8_t> bytes() {
    const auto* p = reinterpret_cast<const std::uint8_t*>(buf_.getBuffer());
    return {p, p + cdr_.getSerializedDataLength()};
  }
  void header(const Header& h) {
    cdr_.serialize(h.stamp.sec);
    cdr_.serialize(h.stamp.nanosec);
    cdr_.serialize(h.frame_id);
  }
  void point(const Point& p) {
    cdr_.serialize(p.x);
    cdr_.serialize(p.y);
    cdr_.serialize(p.z);
  }
  void length(std::size_t n) {
    if (n > UINT32_MAX) throw Error(ErrorKind::kInternal, "a ROS 2 sequence of over 2^32 items");
    cdr_.serialize(static_cast<std::uint32_t>(n));
  }

 private:
  fcdr::FastBuffer buf_;
  fcdr::Cdr cdr_;
};

/// Serializes with `fill`, mapping Fast CDR's exceptions (out of memory) to an Error.
template <class F>
std::vector<std::uint8_t> serialize(const char* type, F fill) {
  try {
    Out o;
    fill(o);
    return o.bytes();
  } catch (const fcdr::exception::Exception& e) {
    throw Error(ErrorKind::kInternal, std::string("cannot serialize a ") + type + ": " + e.what());
  }
}

const std::string kSep = "\n" + std::string(80, '=') + "\n";

/// A definition: the type's fields, then its dependencies' (name, fields).
std::string assemble(const std::string& main,
                     const std::vector<std::pair<std::string, std::string>>& deps) {
  std::string s = main;
  for (const auto& [name, text] : deps) s += kSep + "MSG: " + name + "\n" + text;
  return s + "\n";
}

// The standard ROS 2 (Humble) definitions: fields and constants of each .msg file.
const char* const kTime = "int32 sec\nuint32 nanosec";
const char* const kHeader = "builtin_interfaces/Time stamp\nstring frame_id";
const char* const kPoint = "float64 x\nfloat64 y\nfloat64 z";
const char* const kQuaternion = "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1";
const char* const kPose = "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation";

std::map<std::string, std::string> makeDefinitions() {
  std::map<std::string, std::string> d;
  d["visualization_msgs/msg/MarkerArray"] = assemble(
      "visualization_msgs/Marker[] markers",
      {{"visualization_msgs/Marker",
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\n"
        "int32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\n"
        "int32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\n"
        "int32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n"
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n"
        "geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n"
        "builtin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\n"
        "std_msgs/ColorRGBA[] colors\nstring texture_resource\n"
        "sensor_msgs/CompressedImage texture\nvisualization_msgs/UVCoordinate[] uv_coordinates\n"
        "string text\nstring mesh_resource\nvisualization_msgs/MeshFile mesh_file\n"
        "bool mesh_use_embedded_materials"},
       {"std_msgs/Header", kHeader},
       {"builtin_interfaces/Time", kTime},
       {"geometry_msgs/Pose", kPose},
       {"geometry_msgs/Point", kPoint},
       {"geometry_msgs/Quaternion", kQuaternion},
       {"geometry_msgs/Vector3", kPoint},
       {"std_msgs/ColorRGBA", "float32 r\nfloat32 g\nfloat32 b\nfloat32 a"},
       {"builtin_interfaces/Duration", kTime},
       {"sensor_msgs/CompressedImage", "std_msgs/Header header\nstring format\nuint8[] data"},
       {"visualization_msgs/UVCoordinate", "float32 u\nfloat32 v"},
       {"visualization_msgs/MeshFile", "string filename\nuint8[] data"}});
  d["sensor_msgs/msg/PointCloud2"] = assemble(
      "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\n"
      "bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense",
      {{"std_msgs/Header", kHeader},
       {"builtin_interfaces/Time", kTime},
       {"sensor_msgs/PointField",
        "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\n"
        "uint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\n"
        "string name\nuint32 offset\nuint8 datatype\nuint32 count"}});
  d["grid_map_msgs/msg/GridMap"] = assemble(
      "std_msgs/Header header\ngrid_map_msgs/GridMapInfo info\nstring[] layers\n"
      "string[] basic_layers\nstd_msgs/Float32MultiArray[] data\nuint16 outer_start_index\n"
      "uint16 inner_start_index",
      {{"std_msgs/Header", kHeader},
       {"builtin_interfaces/Time", kTime},
       {"grid_map_msgs/GridMapInfo",
        "float64 resolution\nfloat64 length_x\nfloat64 length_y\ngeometry_msgs/Pose pose"},
       {"geometry_msgs/Pose", kPose},
       {"geometry_msgs/Point", kPoint},
       {"geometry_msgs/Quaternion", kQuaternion},
       {"std_msgs/Float32MultiArray", "std_msgs/MultiArrayLayout layout\nfloat32[] data"},
       {"std_msgs/MultiArrayLayout", "std_msgs/MultiArrayDimension[] dim\nuint32 data_offset"},
       {"std_msgs/MultiArrayDimension", "string label\nuint32 size\nuint32 stride"}});
  d["tf2_msgs/msg/TFMessage"] = assemble(
      "geometry_msgs/TransformStamped[] transforms",
      {{"geometry_msgs/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform"},
       {"std_msgs/Header", kHeader},
       {"builtin_interfaces/Time", kTime},
       {"geometry_msgs/Transform",
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation"},
       {"geometry_msgs/Vector3", kPoint},
       {"geometry_msgs/Quaternion", kQuaternion}});
  return d;
}

}  // namespace

const std::string& definition(const std::string& type) {
  static const std::map<std::string, std::string> defs = makeDefinitions();
  const auto it = defs.find(type);
  if (it == defs.end()) throw Error(ErrorKind::kInternal, "no ROS 2 definition of " + type);
  return it->second;
}

std::vector<std::uint8_t> markerArray(const std::vector<Marker>& markers) {
  return serialize("visualization_msgs/msg/MarkerArray", [&](Out& o) {
    o.length(markers.size());
    for (const Marker& m : markers) {
      o.header(m.header);
      o().serialize(m.ns);
      o().serialize(m.id);
      o().serialize(m.type);
      o().serialize(m.action);
      o.point(m.position);
      for (double q : m.orientation) o().serialize(q);
      o.point(m.scale);
      for (float c : {m.color.r, m.color.g, m.color.b, m.color.a}) o().serialize(c);
      o().serialize(std::int32_t{0});  // lifetime: forever
      o().serialize(std::uint32_t{0});
      o().serialize(m.frame_locked);
      o.length(m.points.size());
      for (const Point& p : m.points) o.point(p);
      o.length(0);                   // colors: the marker's colour for every point
      o().serialize(std::string());  // texture_resource
      o.header({});                  // texture: header, format, data
      o().serialize(std::string());
      o.length(0);
      o.length(0);  // uv_coordinates
      o().serialize(m.text);
      o().serialize(std::string());  // mesh_resource
      o().serialize(std::string());  // mesh_file: filename, data
      o.length(0);
      o().serialize(false);  // mesh_use_embedded_materials
    }
  });
}

std::vector<std::uint8_t> pointCloud2(const Header& header,
                                      const std::vector<std::array<float, 3>>& points) {
  return serialize("sensor_msgs/msg/PointCloud2", [&](Out& o) {
    o.header(header);
    o().serialize(std::uint32_t{1});  // height
    if (points.size() > UINT32_MAX / 12)
      throw Error(ErrorKind::kInternal, "a PointCloud2 of over 2^32 bytes");
    o().serialize(static_cast<std::uint32_t>(points.size()));  // width
    o.length(3);
    const char* names[3] = {"x", "y", "z"};
    for (std::uint32_t f = 0; f < 3; ++f) {
      o().serialize(std::string(names[f]));
      o().serialize(4 * f);             // offset
      o().serialize(std::uint8_t{7});   // FLOAT32
      o().serialize(std::uint32_t{1});  // count
    }
    o().serialize(false);                                           // is_bigendian
    o().serialize(std::uint32_t{12});                               // point_step
    o().serialize(static_cast<std::uint32_t>(12 * points.size()));  // row_step
    o.length(12 * points.size());
    // The points' float32 bytes, little-endian as the machine's (checked at build time).
    static_assert(sizeof(std::array<float, 3>) == 12, "packed xyz");
    o().serializeArray(reinterpret_cast<const std::uint8_t*>(points.data()), 12 * points.size());
    o().serialize(true);  // is_dense
  });
}

std::vector<std::uint8_t> gridMap(const GridMap& m) {
  if (m.layers.size() != m.data.size())
    throw Error(ErrorKind::kInternal, "a GridMap with layers and data of different counts");
  const std::size_t cells = static_cast<std::size_t>(m.size_x) * m.size_y;
  for (const std::vector<float>& d : m.data)
    if (d.size() != cells) throw Error(ErrorKind::kInternal, "a GridMap layer of the wrong size");
  return serialize("grid_map_msgs/msg/GridMap", [&](Out& o) {
    o.header(m.header);
    o().serialize(m.resolution);
    o().serialize(m.resolution * m.size_x);  // length_x
    o().serialize(m.resolution * m.size_y);  // length_y
    o.point(m.center);
    for (double q : {0.0, 0.0, 0.0, 1.0}) o().serialize(q);
    o.length(m.layers.size());
    for (const std::string& l : m.layers) o().serialize(l);
    o.length(0);  // basic_layers
    o.length(m.data.size());
    for (const std::vector<float>& d : m.data) {
      // grid_map's layout of a column-major matrix of size_x rows and size_y columns.
      o.length(2);
      o().serialize(std::string("column_index"));
      o().serialize(m.size_y);
      o().serialize(static_cast<std::uint32_t>(cells));
      o().serialize(std::string("row_index"));
      o().serialize(m.size_x);
      o().serialize(m.size_x);
      o().serialize(std::uint32_t{0});  // data_offset
      o.length(d.size());
      o().serializeArray(d.data(), d.size());
    }
    o().serialize(std::uint16_t{0});  // outer_start_index
    o().serialize(std::uint16_t{0});  // inner_start_index
  });
}

std::vector<std::uint8_t> tfMessage(const std::vector<TransformStamped>& transforms) {
  return serialize("tf2_msgs/msg/TFMessage", [&](Out& o) {
    o.length(transforms.size());
    for (const TransformStamped& t : transforms) {
      o.header(t.header);
      o().serialize(t.child_frame_id);
      for (double v : t.translation) o().serialize(v);
      for (double v : t.rotation) o().serialize(v);
    }
  });
}

}  // namespace footholds::pipeline::ros2out
