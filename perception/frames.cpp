#include "perception/frames.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/console/print.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "common/error.h"
#include "perception/detail/impl.h"

namespace footholds::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Mat = std::array<double, 9>;

bool isZero(const pcl::PointXYZ& p) { return p.x == 0.f && p.y == 0.f && p.z == 0.f; }
bool finite(const pcl::PointXYZ& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

/// Up to `limit` finite, valid points of a cloud, evenly picked (read where they lie).
PclCloud::Ptr subsample(const PointCloud::Impl& c, std::size_t limit) {
  std::size_t n = 0;
  c.forEachChunk([&](const pcl::PointXYZ* p, std::size_t k, std::size_t) {
    for (std::size_t i = 0; i < k; ++i) n += finite(p[i]) && !isZero(p[i]) ? 1 : 0;
  });
  PclCloud::Ptr sub(new PclCloud);
  const std::size_t stride = std::max<std::size_t>(1, n / limit);
  std::size_t j = 0;
  c.forEachChunk([&](const pcl::PointXYZ* p, std::size_t k, std::size_t) {
    for (std::size_t i = 0; i < k; ++i)
      if (finite(p[i]) && !isZero(p[i]) && (j++ % stride) == 0) sub->push_back(p[i]);
  });
  return sub;
}

/// The same subsample from the valid points' count and the runs of the others (no pass over
/// the cloud): the valid points of rank 0, stride, 2 stride, ... read where they lie.
PclCloud::Ptr subsample(const PointCloud::Impl& c, const ValidPoints& v, std::size_t limit) {
  PclCloud::Ptr sub(new PclCloud);
  const std::size_t stride = std::max<std::size_t>(1, v.count / limit);
  sub->reserve(v.count / stride + 1);
  std::size_t skipped = 0;  // invalid points before the current one
  auto run = v.invalid_runs.begin();
  for (std::size_t rank = 0; rank < v.count; rank += stride) {
    while (run != v.invalid_runs.end() && run->first <= rank + skipped) {
      skipped += run->second - run->first;
      ++run;
    }
    sub->push_back(c.point(rank + skipped));
  }
  return sub;
}

/// A cloud moved into the world frame as it is read: world = R p + t, computed in double and
/// rounded to float, point by point (invalid (0, 0, 0) returns become NaN with `drop_zero`).
class Transformed final : public PointSource {
 public:
  Transformed(const PointCloud& base, const Mat& R, const std::array<double, 3>& t, bool drop_zero)
      : PointSource(base.size(), base.impl().width(), base.impl().height()),
        base_(base),
        R_(R),
        t_(t),
        drop_zero_(drop_zero) {}
  void read(std::size_t from, std::size_t n, pcl::PointXYZ* out) const override {
    const PointCloud::Impl& b = base_.impl();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t done = 0; done < n;) {
      const std::size_t k = std::min(PointCloud::Impl::kChunk, n - done);
      // Read into `out` itself (or found in memory), each point then moved where it lies.
      const pcl::PointXYZ* src = b.chunk(from + done, k, out + done);
      for (std::size_t i = 0; i < k; ++i) {
        const pcl::PointXYZ q = src[i];
        pcl::PointXYZ& p = out[done + i];
        p = q;
        if (drop_zero_ && isZero(q)) {
          p.x = p.y = p.z = nan;
          continue;
        }
        const double x = q.x, y = q.y, z = q.z;
        p.x = static_cast<float>(R_[0] * x + R_[1] * y + R_[2] * z + t_[0]);
        p.y = static_cast<float>(R_[3] * x + R_[4] * y + R_[5] * z + t_[1]);
        p.z = static_cast<float>(R_[6] * x + R_[7] * y + R_[8] * z + t_[2]);
      }
      done += k;
    }
  }

 private:
  PointCloud base_;
  Mat R_;
  std::array<double, 3> t_;
  bool drop_zero_;
};

struct Plane {
  std::array<double, 4> coef;  ///< unit normal n and d: n . p + d = 0
  std::size_t inliers = 0;
};

/// The plane with the most points within 2 cm (sample consensus), optionally one whose
/// normal lies within 5 degrees of z.
std::optional<Plane> fitPlane(const PclCloud::Ptr& sub, int iterations, bool horizontal) {
  if (sub->size() < 50) return std::nullopt;
  // PCL prints its own diagnostics ("RANSAC found no model"); the result says it all.
  static const bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(horizontal ? pcl::SACMODEL_PERPENDICULAR_PLANE : pcl::SACMODEL_PLANE);
  if (horizontal) {
    seg.setAxis(Eigen::Vector3f(0.f, 0.f, 1.f));
    seg.setEpsAngle(static_cast<float>(5.0 * kPi / 180.0));
  }
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(0.02);
  seg.setMaxIterations(iterations);
  seg.setInputCloud(sub);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coef;
  seg.segment(inliers, coef);
  if (coef.values.size() != 4 || inliers.indices.empty()) return std::nullopt;
  const double norm = std::sqrt(coef.values[0] * coef.values[0] + coef.values[1] * coef.values[1] +
                                coef.values[2] * coef.values[2]);
  if (!(norm > 0.0)) return std::nullopt;
  return Plane{
      {coef.values[0] / norm, coef.values[1] / norm, coef.values[2] / norm, coef.values[3] / norm},
      inliers.indices.size()};
}

/// The dominant plane, when a fifth of the points at least lie on it.
std::optional<std::array<double, 4>> dominantPlane(const PointCloud::Impl& c) {
  const PclCloud::Ptr sub = subsample(c, 10000);
  const std::optional<Plane> p = fitPlane(sub, 500, false);
  if (!p || p->inliers * 5 < sub->size()) return std::nullopt;
  return p->coef;
}

double tiltDeg(const std::array<double, 4>& n) {
  return std::acos(std::min(1.0, std::fabs(n[2]))) * 180.0 / kPi;
}

bool identity(const Mat& R, const std::array<double, 3>& t) {
  const Mat I{1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int i = 0; i < 9; ++i)
    if (std::fabs(R[i] - I[i]) > 1e-9) return false;
  return t[0] == 0.0 && t[1] == 0.0 && t[2] == 0.0;
}

}  // namespace

Mat quaternionMatrix(double x, double y, double z, double w) {
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  FOOTHOLDS_REQUIRE(n > 0.0 && std::isfinite(n), "a quaternion must not be zero");
  x /= n, y /= n, z /= n, w /= n;
  return {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
          2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
          2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
}

Mat rotationToUp(const std::array<double, 3>& up) {
  const double n = std::sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
  FOOTHOLDS_REQUIRE(n > 0.0 && std::isfinite(n), "the up direction must not be zero");
  const double a[3] = {up[0] / n, up[1] / n, up[2] / n};
  // Axis a x z, angle acos(a . z) (Rodrigues); the half-turn about x when a = -z.
  const double c = a[2];
  if (c < -1.0 + 1e-12) return {1, 0, 0, 0, -1, 0, 0, 0, -1};
  const double kx = a[1], ky = -a[0];  // a x (0, 0, 1)
  const double f = 1.0 / (1.0 + c);
  return {c + kx * kx * f, kx * ky * f, ky, kx * ky * f, c + ky * ky * f, -kx, -ky, kx, c};
}

PointCloud cloudToWorld(const PointCloud& in, const FrameOptions& frame,
                        const std::optional<std::array<double, 7>>& viewpoint, bool drop_zero,
                        FrameInfo* info) {
  frame.validate();
  FrameInfo fi;
  const PointCloud::Impl& src = in.impl();
  if (frame.pose) {
    const auto& p = *frame.pose;
    fi.source = "pose";
    fi.rotation = quaternionMatrix(p[3], p[4], p[5], p[6]);
    fi.translation = {p[0], p[1], p[2]};
  } else if (frame.up) {
    fi.source = "up";
    fi.rotation = rotationToUp(*frame.up);
  } else if (frame.level) {
    const std::optional<std::array<double, 4>> plane = dominantPlane(src);
    if (!plane)
      throw Error(ErrorKind::kInput,
                  "--level: no dominant plane in the cloud (fewer than a fifth of its points "
                  "lie on one plane); give --up or --pose instead");
    std::array<double, 3> n{(*plane)[0], (*plane)[1], (*plane)[2]};
    // Up points to the side of the cloud's origin (where a sensor records from) when the
    // origin is clear of the plane, else to +z of the cloud's frame.
    const double side = (*plane)[3];  // n . 0 + d
    const bool flip = std::fabs(side) > 0.1 ? side < 0.0 : n[2] < 0.0;
    if (flip) n = {-n[0], -n[1], -n[2]};
    fi.source = "level";
    fi.rotation = rotationToUp(n);
  } else if (viewpoint) {
    const auto& v = *viewpoint;
    const Mat R = quaternionMatrix(v[3], v[4], v[5], v[6]);
    if (!identity(R, {v[0], v[1], v[2]})) {
      fi.source = "viewpoint";
      fi.rotation = R;
      fi.translation = {v[0], v[1], v[2]};
    }
  }
  // Without a transform the markers stay where they are (filterCloud drops and counts them):
  // no copy, no pass.
  if (fi.source == "none") {
    if (info) *info = fi;
    return in;
  }
  std::size_t zeros = 0;
  if (drop_zero)
    src.forEachChunk([&](const pcl::PointXYZ* p, std::size_t n, std::size_t) {
      for (std::size_t i = 0; i < n; ++i) zeros += isZero(p[i]) ? 1 : 0;
    });
  fi.zero_points = zeros;
  if (info) *info = fi;
  // Not copied: each point is moved into the world as it is read (the layout kept).
  return wrap(std::make_shared<Transformed>(in, fi.rotation, fi.translation, drop_zero));
}

std::optional<double> dominantPlaneTilt(const PointCloud& cloud, const ValidPoints* valid) {
  // A cheap look: a few thousand points. A z-up cloud has a near-horizontal plane (a floor, a
  // tread) holding a good share of them, even where a tilted plane (through a staircase's
  // nosings) holds more.
  const PclCloud::Ptr sub = valid && valid->complete ? subsample(cloud.impl(), *valid, 2500)
                                                     : subsample(cloud.impl(), 2500);
  const std::optional<Plane> p = fitPlane(sub, 150, false);
  if (!p || p->inliers * 5 < sub->size()) return std::nullopt;
  const double tilt = tiltDeg(p->coef);
  if (tilt <= 5.0) return tilt;
  const std::optional<Plane> h = fitPlane(sub, 150, true);
  if (h && h->inliers * 3 >= p->inliers) return tiltDeg(h->coef);
  return tilt;
}

}  // namespace footholds::perception
