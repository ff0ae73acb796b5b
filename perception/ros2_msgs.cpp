#include "perception/ros2_msgs.h"

#include <cstring>

#include "common/error.h"

namespace footholds::perception::ros2 {
namespace {

/// Reads CDR: little- or big-endian by the encapsulation header; alignment from the header's
/// end, at most 8 (CDR) or 4 (plain CDR2).
class Cdr {
 public:
  Cdr(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {
    if (size < 4) fail("shorter than its 4-byte encapsulation header");
    if (data[0] != 0 || data[1] > 0x07 || (data[1] > 0x01 && data[1] < 0x06))
      fail("unknown CDR encapsulation 0x" + hex(data[0]) + hex(data[1]) +
           " (expected plain CDR, 0x0000 or 0x0001)");
    little_ = (data[1] & 1) != 0;
    max_align_ = data[1] >= 0x06 ? 4 : 8;
    at_ = 4;
  }
  std::uint8_t u8() { return *take(1, 1); }
  bool boolean() { return u8() != 0; }
  std::uint32_t u32() { return static_cast<std::uint32_t>(num(4)); }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  double f64() {
    const std::uint64_t b = num(8);
    double d;
    std::memcpy(&d, &b, 8);
    return d;
  }
  std::string string() {
    const std::uint32_t len = u32();
    if (len == 0) return {};  // some writers omit the terminator of an empty string
    const std::uint8_t* s = take(len, 1);
    std::size_t n = len;
    if (s[n - 1] == 0) --n;
    return std::string(reinterpret_cast<const char*>(s), n);
  }
  /// A sequence's length, checked against the bytes left (each element takes `min_size`).
  std::uint32_t length(std::size_t min_size, const char* what) {
    const std::uint32_t k = u32();
    if (static_cast<std::uint64_t>(k) * min_size > n_ - at_)
      fail(std::string("the sequence '") + what + "' claims " + std::to_string(k) +
           " elements, more than the message's " + std::to_string(n_) + " bytes hold");
    return k;
  }
  const std::uint8_t* bytes(std::uint32_t k) { return take(k, 1); }
  void header(Header& h) {
    h.sec = i32();
    h.nanosec = u32();
    h.frame_id = string();
  }
  void transform(Transform& t) {
    for (double& v : t.translation) v = f64();
    for (double& v : t.rotation) v = f64();
  }

 private:
  [[noreturn]] static void fail(const std::string& what) { throw Error(ErrorKind::kInput, what); }
  static std::string hex(std::uint8_t b) {
    const char* d = "0123456789abcdef";
    return {d[b >> 4], d[b & 15]};
  }
  const std::uint8_t* take(std::size_t k, std::size_t align) {
    const std::size_t a = std::min(align, max_align_);
    const std::size_t pad = (a - (at_ - 4) % a) % a;
    if (pad > n_ - at_ || k > n_ - at_ - pad)
      fail("truncated: a field runs past the message's " + std::to_string(n_) + " bytes");
    at_ += pad;
    const std::uint8_t* q = p_ + at_;
    at_ += k;
    return q;
  }
  std::uint64_t num(std::size_t k) {
    const std::uint8_t* q = take(k, k);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < k; ++i)
      v |= static_cast<std::uint64_t>(q[little_ ? i : k - 1 - i]) << (8 * i);
    return v;
  }

  const std::uint8_t* p_;
  std::size_t n_, at_ = 0, max_align_ = 8;
  bool little_ = true;
};

}  // namespace

PointCloud2 decodePointCloud2(const std::uint8_t* data, std::size_t size) {
  Cdr c(data, size);
  PointCloud2 m;
  c.header(m.header);
  m.height = c.u32();
  m.width = c.u32();
  const std::uint32_t nf = c.length(13, "fields");  // name (4+), offset, datatype, count
  m.fields.resize(nf);
  for (PointField& f : m.fields) {
    f.name = c.string();
    f.offset = c.u32();
    f.datatype = c.u8();
    f.count = c.u32();
  }
  m.is_bigendian = c.boolean();
  m.point_step = c.u32();
  m.row_step = c.u32();
  const std::uint32_t nd = c.length(1, "data");
  const std::uint8_t* d = c.bytes(nd);
  m.data.assign(d, d + nd);
  m.is_dense = c.boolean();
  return m;
}

std::size_t pointCloud2Points(const std::uint8_t* data, std::size_t size) {
  Cdr c(data, size);
  Header h;
  c.header(h);
  const std::uint32_t height = c.u32();
  return static_cast<std::size_t>(c.u32()) * height;
}

std::vector<TransformStamped> decodeTfMessage(const std::uint8_t* data, std::size_t size) {
  Cdr c(data, size);
  const std::uint32_t n = c.length(68, "transforms");  // header 12+, child 4+, 7 doubles
  std::vector<TransformStamped> out(n);
  for (TransformStamped& t : out) {
    c.header(t.header);
    t.child_frame_id = c.string();
    c.transform(t.transform);
  }
  return out;
}

Odometry decodeOdometry(const std::uint8_t* data, std::size_t size) {
  Cdr c(data, size);
  Odometry m;
  c.header(m.header);
  m.child_frame_id = c.string();
  c.transform(m.pose);
  for (int i = 0; i < 36; ++i) c.f64();  // pose covariance
  for (double& v : m.linear) v = c.f64();
  for (double& v : m.angular) v = c.f64();
  for (int i = 0; i < 36; ++i) c.f64();  // twist covariance
  return m;
}

}  // namespace footholds::perception::ros2
