#include "perception/stages.h"

#include <octomap/octomap.h>
#include <pcl/filters/crop_box.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

#include "common/error.h"
#include "perception/detail/impl.h"
#include "perception/edges.h"
#include "perception/surfaces.h"

namespace footholds::perception {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
static_assert(sizeof(pcl::index_t) == sizeof(std::int32_t), "CloudScan keeps PCL's 32-bit indices");

/// The transform world -> push-plane frame (s along d, l across, z up, origin at the CoM).
Eigen::Affine3f worldToPlane(const PushPlane& p) {
  Eigen::Matrix3f R;
  R << static_cast<float>(p.dx()), static_cast<float>(p.dy()), 0.f, static_cast<float>(-p.dy()),
      static_cast<float>(p.dx()), 0.f, 0.f, 0.f, 1.f;
  Eigen::Affine3f T = Eigen::Affine3f::Identity();
  T.linear() = R;
  T.translation() =
      -R * Eigen::Vector3f(static_cast<float>(p.com().x), static_cast<float>(p.com().y),
                           static_cast<float>(p.com().z));
  return T;
}

/// Grid indices k with s_k = k * step in [s_min, s_max].
std::pair<long, long> binRange(const FilterOptions& f, const SliceOptions& slice) {
  return {static_cast<long>(std::ceil(-f.crop_behind / slice.step - 1e-9)),
          static_cast<long>(std::floor(f.crop_radius / slice.step + 1e-9))};
}

/// Organized clouds: whether pixel i survives the image-neighbour test (see filterCloud).
class NeighbourTest {
 public:
  NeighbourTest(const PointCloud::Impl& c, const FilterOptions& f, const Vec3& o)
      : c_(c),
        w_(static_cast<long>(c.width())),
        h_(static_cast<long>(c.height())),
        cos2_veil_(std::pow(std::cos(f.veil_angle * 3.14159265358979323846 / 180.0), 2)),
        support_(f.min_support),
        drop_zero_(f.drop_zero_points),
        ox_(o.x),
        oy_(o.y),
        oz_(o.z) {}

  [[nodiscard]] bool keep(std::size_t i) const {
    const long u = static_cast<long>(i) % w_, v = static_cast<long>(i) / w_;
    const pcl::PointXYZ p = c_.point(i);
    double rx = p.x - ox_, ry = p.y - oy_, rz = p.z - oz_;
    const double rn = std::sqrt(rx * rx + ry * ry + rz * rz);
    if (!(rn > 0.0)) return false;
    rx /= rn, ry /= rn, rz /= rn;
    // The 4 neighbours in the order (0,-1) (-1,0) | (1,0) (0,1): n and 3 - n are opposite.
    static constexpr int kDu[4] = {0, -1, 1, 0};
    static constexpr int kDv[4] = {-1, 0, 0, 1};
    int veil[4];
    int support = 0;
    for (int n = 0; n < 4; ++n) {
      veil[n] = -1;  // no neighbour
      const long uu = u + kDu[n], vv = v + kDv[n];
      if (uu < 0 || vv < 0 || uu >= w_ || vv >= h_) continue;
      const pcl::PointXYZ q = c_.point(static_cast<std::size_t>(vv * w_ + uu));
      if (!(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z))) continue;
      if (drop_zero_ && q.x == 0.f && q.y == 0.f && q.z == 0.f) continue;  // an invalid marker
      const double dx = q.x - p.x, dy = q.y - p.y, dz = q.z - p.z;
      const double d2 = dx * dx + dy * dy + dz * dz;
      const double along = dx * rx + dy * ry + dz * rz;
      const bool on_ray = d2 > 0.0 && along * along > cos2_veil_ * d2;
      veil[n] = on_ray ? 1 : 0;
      support += on_ray ? 0 : 1;
    }
    if (support < support_) return false;
    for (int n = 0; n < 2; ++n)
      if (veil[n] == 1 && veil[3 - n] == 1) return false;  // hangs between two surfaces
    return true;
  }

 private:
  const PointCloud::Impl& c_;
  long w_, h_;
  double cos2_veil_;
  int support_;
  bool drop_zero_;  ///< (0, 0, 0) neighbours are invalid-return markers, not points
  double ox_, oy_, oz_;
};

/// The crop corridor as a point test in push-plane coordinates (the box filterCloud keeps).
struct CorridorTest {
  const PushPlane& plane;
  double s0, s1, l, z0, z1;
  [[nodiscard]] bool inside(const pcl::PointXYZ& p) const {
    const double s = plane.s(p.x, p.y), lat = plane.lateral(p.x, p.y), z = p.z - plane.com().z;
    return s >= s0 && s <= s1 && std::fabs(lat) <= l && z >= z0 && z <= z1;
  }
};

/// atan2(y, x) to within kBearingError (Abramowitz and Stegun 4.4.49: atan on [0, 1] to 2e-8
/// rad), without a call into libm: one for every point of a cloud, where a window around it
/// is all that is needed.
constexpr double kBearingError = 1e-6;
inline double bearing(double y, double x) {
  const double ax = std::fabs(x), ay = std::fabs(y);
  const bool steep = ay > ax;
  const double q = steep ? ax / ay : (ax > 0.0 ? ay / ax : 0.0), q2 = q * q;
  double t =
      q *
      (0.9999993329 +
       q2 * (-0.3332985605 +
             q2 * (0.1994653599 +
                   q2 * (-0.1390853351 +
                         q2 * (0.0964200441 +
                               q2 * (-0.0559098861 + q2 * (0.0218612288 - q2 * 0.0040540580)))))));
  if (steep) t = 1.5707963267948966 - t;
  if (x < 0.0) t = 3.14159265358979323846 - t;
  return y < 0.0 ? -t : t;
}

/// The push planes through one CoM by angle: which of them a point may lie near (within w
/// of the plane's line), without testing them all. Planes are candidates when their angle is
/// within asin(w / r) of the point's bearing or of its opposite (r: its distance from the CoM).
class PlaneFan {
 public:
  explicit PlaneFan(const std::vector<PushPlane>& planes) : com_(planes.front().com()) {
    for (std::size_t i = 0; i < planes.size(); ++i)
      by_angle_.emplace_back(std::atan2(planes[i].dy(), planes[i].dx()), i);
    std::sort(by_angle_.begin(), by_angle_.end());
  }

  /// Calls fn(i) once for each plane i whose line may pass within w of world (x, y).
  template <class F>
  void candidates(double x, double y, double w, F&& fn) const {
    const double rx = x - com_.x, ry = y - com_.y, r2 = rx * rx + ry * ry;
    if (r2 <= 4.0 * w * w || by_angle_.size() < 8) {
      for (const auto& p : by_angle_) fn(p.second);
      return;
    }
    // asin(w / r) <= (pi / 2) (w / r) for w / r <= 1/2: a window at least as wide.
    // (The point's bearing to within kBearingError, the window widened by it: the planes
    // tested are never fewer than those the exact bearing gives.)
    const double a = 1.5707963267948966 * w / std::sqrt(r2) + 1e-9 + kBearingError,
                 t = bearing(ry, rx);
    window(t, a, fn);
    window(t > 0.0 ? t - kPi : t + kPi, a, fn);  // behind the CoM
  }

 private:
  static constexpr double kPi = 3.14159265358979323846;
  template <class F>
  void window(double centre, double a, F& fn) const {
    // [centre - a, centre + a], wrapped into [-pi, pi] as one or two intervals (a < pi / 4).
    visit(centre - a, centre + a, fn);
    if (centre - a < -kPi) visit(centre - a + 2.0 * kPi, kPi, fn);
    if (centre + a > kPi) visit(-kPi, centre + a - 2.0 * kPi, fn);
  }
  template <class F>
  void visit(double lo, double hi, F& fn) const {
    auto it = std::lower_bound(by_angle_.begin(), by_angle_.end(),
                               std::make_pair(std::max(lo, -kPi), std::size_t{0}));
    for (; it != by_angle_.end() && it->first <= std::min(hi, kPi); ++it) fn(it->second);
  }
  Vec3 com_;
  std::vector<std::pair<double, std::size_t>> by_angle_;
};

}  // namespace

void throwComBelow(double surface_z, double com_z) {
  char b[200];
  std::snprintf(b, sizeof b,
                "--com is below the terrain: the recorded surface above it reaches z = %.3f m, "
                "the CoM is at z = %.3f m, and nothing supports it from below",
                surface_z, com_z);
  throw Error(ErrorKind::kUsage, b);
}

std::vector<std::size_t> countStripPoints(const PointCloud& cloud, const PushPlane& plane,
                                          const FilterOptions& f,
                                          const std::vector<double>& half_widths) {
  return countStripPoints(cloud, std::vector<PushPlane>{plane}, f, half_widths).front();
}

CloudScan scanCloud(const PointCloud& cloud, const std::vector<PushPlane>& planes,
                    const FilterOptions& f, double widest) {
  if (planes.empty()) throw Error(ErrorKind::kUsage, "scanCloud: no push plane");
  const PointCloud::Impl& src = cloud.impl();
  CloudScan scan;
  scan.input = src.size();
  // Candidates are kept with a slack beyond every later test, which rounds in float (PCL's
  // crop box) or adds crop_margin; without a crop, or beyond 32-bit indices, all are.
  scan.all = !f.crop || src.size() > static_cast<std::size_t>(INT32_MAX);
  const PushPlane& plane = planes.front();
  const Vec3& com = plane.com();
  const double m = f.crop_margin;
  const double e = 0.01 + 1e-5 * (std::fabs(com.x) + std::fabs(com.y) + std::fabs(com.z) +
                                  f.crop_radius + f.crop_behind + f.crop_depth);
  const double z0 = com.z - f.crop_depth - m - e, z1 = com.z + m + e;
  const double s0 = -f.crop_behind - m - e, s1 = f.crop_radius + m + e, w = widest + m + e;
  const double dx = plane.dx(), dy = plane.dy();
  const bool one = planes.size() == 1;
  const PlaneFan fan(planes);
  double above = -1e300;
  bool below = false;
  std::size_t finite = 0, zeros = 0;
  // The points are read where they lie (a mapped file), a chunk at a time; only the
  // candidates are copied.
  // The runs of invalid points, up to one per 8 points (a later step picks valid points by
  // rank from them); beyond that they are not kept.
  ValidPoints& valid = scan.valid;
  const std::size_t max_runs = src.size() / 8 + 16;
  valid.complete = true;
  auto invalid = [&](std::size_t i) {
    if (!valid.complete) return;
    if (!valid.invalid_runs.empty() && valid.invalid_runs.back().second == i) {
      ++valid.invalid_runs.back().second;
    } else if (valid.invalid_runs.size() < max_runs) {
      valid.invalid_runs.emplace_back(i, i + 1);
    } else {
      valid.complete = false;
      valid.invalid_runs.clear();
      valid.invalid_runs.shrink_to_fit();
    }
  };
  // Room for the candidates of a typical corridor (untouched room costs nothing).
  if (!scan.all) {
    scan.candidates.reserve(src.size() / 4 + 64);
    scan.points.reserve(src.size() / 4 + 64);
  }
  src.forEachChunk([&](const pcl::PointXYZ* chunk, std::size_t k, std::size_t first) {
    for (std::size_t j = 0; j < k; ++j) {
      const pcl::PointXYZ& p = chunk[j];
      if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) {
        invalid(first + j);
        continue;
      }
      const bool marker = p.x == 0.f && p.y == 0.f && p.z == 0.f;
      if (marker) invalid(first + j);
      valid.count += marker ? 0 : 1;
      const bool zero = f.drop_zero_points && marker;
      if (zero) {
        ++zeros;
      } else {
        ++finite;
        // Is the CoM inside or under the ground? (see filterCloud)
        const double cx = p.x - com.x, cy = p.y - com.y, d2 = cx * cx + cy * cy;
        if (d2 <= 0.0225) {
          if (d2 <= 0.01 && p.z > com.z && p.z <= com.z + 1.0) above = std::max(above, double{p.z});
          if (p.z <= com.z && p.z >= com.z - f.crop_depth) below = true;
        }
      }
      if (scan.all || p.z < z0 || p.z > z1) continue;
      bool inside = false;
      if (one) {
        const double rx = p.x - com.x, ry = p.y - com.y;
        const double s = rx * dx + ry * dy, l = -rx * dy + ry * dx;
        inside = s >= s0 && s <= s1 && std::fabs(l) <= w;
      } else {
        fan.candidates(p.x, p.y, w, [&](std::size_t q) {
          if (inside) return;
          const double s = planes[q].s(p.x, p.y);
          inside = s >= s0 && s <= s1 && std::fabs(planes[q].lateral(p.x, p.y)) <= w;
        });
      }
      if (inside) {
        scan.candidates.push_back(static_cast<std::int32_t>(first + j));
        scan.points.push_back({p.x, p.y, p.z});
      }
    }
  });
  scan.finite = finite;
  scan.zero_points = zeros;
  scan.above = above;
  scan.below = below;
  return scan;
}

std::vector<std::vector<std::size_t>> countStripPoints(const PointCloud& cloud,
                                                       const std::vector<PushPlane>& planes,
                                                       const FilterOptions& f,
                                                       const std::vector<double>& half_widths) {
  if (planes.empty()) return {};
  const double widest =
      half_widths.empty() ? 0.0 : *std::max_element(half_widths.begin(), half_widths.end());
  return countStripPoints(cloud, scanCloud(cloud, planes, f, widest), planes, f, half_widths);
}

std::vector<std::vector<std::size_t>> countStripPoints(const PointCloud& cloud,
                                                       const CloudScan& scan,
                                                       const std::vector<PushPlane>& planes,
                                                       const FilterOptions& f,
                                                       const std::vector<double>& half_widths) {
  const double widest =
      half_widths.empty() ? 0.0 : *std::max_element(half_widths.begin(), half_widths.end());
  std::vector<std::vector<std::size_t>> n(planes.size(),
                                          std::vector<std::size_t>(half_widths.size(), 0));
  if (planes.empty()) return n;
  const PlaneFan fan(planes);
  const double z_top = planes.front().com().z;
  auto count = [&](float x, float y, float z) {
    if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) return;
    if (z - z_top < -f.crop_depth || z - z_top > 0.0) return;  // as CorridorTest's z
    fan.candidates(x, y, widest, [&](std::size_t i) {
      const PushPlane& plane = planes[i];
      const double s = plane.s(x, y);
      if (s < -f.crop_behind || s > f.crop_radius) return;
      const double l = std::fabs(plane.lateral(x, y));
      if (l > widest) return;
      for (std::size_t k = 0; k < half_widths.size(); ++k) n[i][k] += l <= half_widths[k] ? 1 : 0;
    });
  };
  if (scan.all) {
    cloud.impl().forEachChunk([&](const pcl::PointXYZ* p, std::size_t k, std::size_t) {
      for (std::size_t i = 0; i < k; ++i) count(p[i].x, p[i].y, p[i].z);
    });
  } else {
    for (const Point3f& p : scan.points) count(p.x, p.y, p.z);
  }
  return n;
}

PointCloud filterCloud(const PointCloud& in, const PushPlane& plane, const FilterOptions& f,
                       const SliceOptions& slice, FilterCounts* counts, const Vec3& view_origin,
                       PointCloud* cropped, const std::optional<Vec3>& sensor,
                       PointCloud* dropped) {
  return filterCloud(in, CropRegion{{plane}, {slice.half_width}}, f, counts, view_origin, cropped,
                     sensor, dropped);
}

PointCloud filterCloud(const PointCloud& in, const CropRegion& region, const FilterOptions& f,
                       FilterCounts* counts, const Vec3& view_origin, PointCloud* cropped,
                       const std::optional<Vec3>& sensor, PointCloud* dropped) {
  if (region.planes.empty() || region.planes.size() != region.half_widths.size())
    throw Error(ErrorKind::kUsage, "filterCloud: a crop region needs one half-width per plane");
  const double widest = *std::max_element(region.half_widths.begin(), region.half_widths.end());
  return filterCloud(in, region, f, scanCloud(in, region.planes, f, widest), counts, view_origin,
                     cropped, sensor, dropped);
}

PointCloud filterCloud(const PointCloud& in, const CropRegion& region, const FilterOptions& f,
                       const CloudScan& scan, FilterCounts* counts, const Vec3& view_origin,
                       PointCloud* cropped, const std::optional<Vec3>& sensor,
                       PointCloud* dropped) {
  if (region.planes.empty() || region.planes.size() != region.half_widths.size())
    throw Error(ErrorKind::kUsage, "filterCloud: a crop region needs one half-width per plane");
  const PushPlane& plane = region.planes.front();
  const bool one = region.planes.size() == 1;
  const PlaneFan fan(region.planes);
  const double widest =
      *std::max_element(region.half_widths.begin(), region.half_widths.end()) + f.crop_margin;
  // Whether a point lies in some corridor of the region (crop_margin included), testing only
  // the planes near it.
  auto inRegion = [&](const pcl::PointXYZ& p) {
    const double m = f.crop_margin, dz = p.z - plane.com().z;
    if (dz < -f.crop_depth - m || dz > m) return false;
    bool inside = false;
    fan.candidates(p.x, p.y, widest, [&](std::size_t i) {
      if (inside) return;
      const double s = region.planes[i].s(p.x, p.y);
      if (s < -f.crop_behind - m || s > f.crop_radius + m) return;
      inside = std::fabs(region.planes[i].lateral(p.x, p.y)) <= region.half_widths[i] + m;
    });
    return inside;
  };
  FilterCounts c;
  const PointCloud::Impl& src = in.impl();
  c.input = src.size();
  c.zero_points = scan.zero_points;
  c.finite = scan.finite;
  if (c.finite == 0) throw Error(ErrorKind::kInput, "the cloud has no finite point");
  // Is the CoM inside or under the ground? The recorded surface lies just above it in its
  // column (within 0.1 m horizontally, 1 m up) and nothing supports it from below (within
  // 0.15 m horizontally, down to crop_depth): found in the scan's pass.
  if (scan.above > -1e300 && !scan.below) throwComBelow(scan.above, plane.com().z);
  // From here on only the scan's candidates are looked at (all points without a crop).
  FOOTHOLDS_REQUIRE(scan.all || scan.points.size() == scan.candidates.size(),
                    "a scan of the cloud (scanCloud)");
  const std::size_t n = scan.all ? src.size() : scan.candidates.size();
  auto valid = [&](const pcl::PointXYZ& p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
           !(f.drop_zero_points && p.x == 0.f && p.y == 0.f && p.z == 0.f);
  };
  PclCloud::Ptr cur(new PclCloud);
  const bool organized = src.height() > 1 && src.width() > 1 &&
                         static_cast<std::size_t>(src.width()) * src.height() == src.size();
  const auto m = f.crop_margin;
  const CorridorTest box{plane,
                         -f.crop_behind - m,
                         f.crop_radius + m,
                         region.half_widths.front() + m,
                         -f.crop_depth - m,
                         m};
  auto inCrop = [&](const pcl::PointXYZ& p) {
    return !f.crop || (one ? box.inside(p) : inRegion(p));
  };
  // The pool: the candidates that are valid and, on an organized cloud, pass the
  // image-neighbour test (which needs the layout: it runs on the source).
  PclCloud::Ptr pool(new PclCloud);
  pool->reserve(n);
  const bool neighbours = organized && f.flying_pixels;
  const std::optional<NeighbourTest> test =
      neighbours ? std::optional<NeighbourTest>(std::in_place, src, f, view_origin) : std::nullopt;
  auto consider = [&](std::size_t i, const pcl::PointXYZ& p) {
    if (!valid(p)) return;
    if (test && !test->keep(i)) {
      if (inCrop(p)) ++c.flying_pixels;  // counted in the corridor only
      return;
    }
    pool->push_back(p);
  };
  if (scan.all) {
    src.forEachChunk([&](const pcl::PointXYZ* p, std::size_t k, std::size_t first) {
      for (std::size_t j = 0; j < k; ++j) consider(first + j, p[j]);
    });
  } else {
    for (std::size_t k = 0; k < n; ++k) {
      const Point3f& q = scan.points[k];
      consider(static_cast<std::size_t>(scan.candidates[k]), pcl::PointXYZ(q.x, q.y, q.z));
    }
  }
  // Layers no sensor could see as a surface (haze, ghost returns, tops seen from below),
  // judged column by column over the whole pool: every column a corridor's slice uses lies
  // inside the scan's candidates whole, so a run and an atlas judge it alike.
  if (f.surfaces.enabled && !pool->empty()) {
    std::vector<Point3f> pts(pool->size());
    for (std::size_t i = 0; i < pool->size(); ++i)
      pts[i] = {(*pool)[i].x, (*pool)[i].y, (*pool)[i].z};
    SurfaceCounts sc;
    const std::vector<SurfaceVerdict> v = judgeSurfaces(pts, sensor, f.surfaces, &sc);
    c.origin_rejected_share = sc.origin_rejected ? sc.rejected_share : 0.0;
    PclCloud::Ptr kept(new PclCloud), gone(new PclCloud);
    kept->reserve(pool->size());
    for (std::size_t i = 0; i < pool->size(); ++i) {
      const pcl::PointXYZ& p = (*pool)[i];
      if (v[i] == SurfaceVerdict::kKept) {
        kept->push_back(p);
      } else if (inCrop(p)) {  // counted and shown in the corridor only
        gone->push_back(p);
        ++(v[i] == SurfaceVerdict::kHaze ? c.haze_points : c.unseen_top_points);
      }
    }
    pool = kept;
    if (dropped) *dropped = wrap(gone);
  }
  if (f.crop && (neighbours || !one)) {
    for (const pcl::PointXYZ& p : *pool)
      if (inCrop(p)) cur->push_back(p);
  } else if (f.crop) {
    // The corridor reaches crop_margin beyond the slice range on every side, so that no
    // voxel-grid leaf the slice uses straddles the crop: cropping then leaves the profile
    // unchanged (up to float rounding of the voxel centroids).
    const auto mf = static_cast<float>(f.crop_margin);
    const float half = static_cast<float>(region.half_widths.front()) + mf;
    pcl::CropBox<pcl::PointXYZ> crop;
    crop.setMin(Eigen::Vector4f(static_cast<float>(-f.crop_behind) - mf, -half,
                                static_cast<float>(-f.crop_depth) - mf, 1.f));
    crop.setMax(Eigen::Vector4f(static_cast<float>(f.crop_radius) + mf, half, mf, 1.f));
    crop.setTransform(worldToPlane(plane));
    // The pool is a small cloud of its own: PCL's crop box sizes its work by its input
    // cloud, not by the indices it is given.
    crop.setInputCloud(pool);
    crop.filter(*cur);
  } else {
    cur = pool;
  }
  c.cropped = cur->size();
  if (cur->empty()) {
    throw Error(ErrorKind::kInput, "no point of the cloud lies near the push plane (within " +
                                       std::to_string(f.crop_radius) + " m ahead of the CoM, " +
                                       std::to_string(f.crop_depth) +
                                       " m below it): check --com and --vel");
  }
  if (cropped) *cropped = wrap(cur);
  if (f.voxel_size > 0.0) {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    const auto leaf = static_cast<float>(f.voxel_size);
    grid.setLeafSize(leaf, leaf, leaf);
    if (f.min_points_per_voxel > 1)
      grid.setMinimumPointsNumberPerVoxel(static_cast<unsigned>(f.min_points_per_voxel));
    grid.setInputCloud(cur);
    PclCloud::Ptr out(new PclCloud);
    grid.filter(*out);
    cur = out;
  }
  c.voxelized = cur->size();
  if (f.outlier_neighbors > 0 && cur->size() > static_cast<std::size_t>(f.outlier_neighbors)) {
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setMeanK(f.outlier_neighbors);
    sor.setStddevMulThresh(f.outlier_stddev);
    sor.setInputCloud(cur);
    PclCloud::Ptr out(new PclCloud);
    sor.filter(*out);
    cur = out;
  }
  c.inliers = cur->size();
  if (counts) *counts = c;
  return wrap(cur);
}

namespace {

/// The corridor a crop keeps, in push-plane coordinates (s, l, z - com.z).
struct Corridor {
  double s0, s1, l, z0, z1;
};

Corridor corridorOf(const FilterOptions& f, const SliceOptions& slice) {
  const double m = f.crop_margin;
  return {-f.crop_behind - m, f.crop_radius + m, slice.half_width + m, -f.crop_depth - m, m};
}

/// The parameter t in [0, 1] where the segment a -> b (plane coordinates) enters the box,
/// or 0 when a is inside (slab method).
double entryParameter(const double a[3], const double b[3], const Corridor& c) {
  const double lo[3] = {c.s0, -c.l, c.z0}, hi[3] = {c.s1, c.l, c.z1};
  double t0 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double d = b[i] - a[i];
    if (d == 0.0) continue;
    const double ta = (lo[i] - a[i]) / d, tb = (hi[i] - a[i]) / d;
    t0 = std::max(t0, std::min(ta, tb));
  }
  return std::min(t0, 1.0);
}

}  // namespace

namespace {

/// A set of OctoMap keys in one flat table (open addressing, linear probing), the keys packed
/// into 48 bits.
class FlatKeySet {
 public:
  explicit FlatKeySet(std::size_t expected) {
    std::size_t cap = 1024;
    while (cap < 2 * expected && cap < (std::size_t{1} << 30)) cap *= 2;
    reset(slots_, cap);
  }
  void insert(const octomap::OcTreeKey& k) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    if (place(slots_, pack(k))) ++size_;
  }
  [[nodiscard]] bool contains(const octomap::OcTreeKey& k) const {
    const std::uint64_t v = pack(k);
    for (std::size_t i = hash(v, bits_);; i = (i + 1) & (slots_.size() - 1)) {
      if (slots_[i] == v) return true;
      if (slots_[i] == kEmpty) return false;
    }
  }
  template <class F>
  void forEach(F&& f) const {
    for (const std::uint64_t v : slots_)
      if (v != kEmpty)
        f(octomap::OcTreeKey(static_cast<octomap::key_type>(v >> 32),
                             static_cast<octomap::key_type>(v >> 16 & 0xffff),
                             static_cast<octomap::key_type>(v & 0xffff)));
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // never a 48-bit key
  static std::uint64_t pack(const octomap::OcTreeKey& k) {
    return std::uint64_t{k[0]} << 32 | std::uint64_t{k[1]} << 16 | std::uint64_t{k[2]};
  }
  /// Fibonacci hashing: the product's top `bits` bits.
  static std::size_t hash(std::uint64_t v, int bits) {
    return static_cast<std::size_t>((v * 0x9E3779B97F4A7C15ull) >> (64 - bits));
  }
  void reset(std::vector<std::uint64_t>& slots, std::size_t cap) {
    slots.clear();
    slots.reserve(cap);
    adviseHugePages(slots.data(), cap * sizeof(std::uint64_t));
    slots.assign(cap, kEmpty);
    bits_ = 0;
    while ((std::size_t{1} << bits_) < cap) ++bits_;
  }
  bool place(std::vector<std::uint64_t>& slots, std::uint64_t v) const {
    for (std::size_t i = hash(v, bits_);; i = (i + 1) & (slots.size() - 1)) {
      if (slots[i] == v) return false;
      if (slots[i] == kEmpty) {
        slots[i] = v;
        return true;
      }
    }
  }
  void grow() {
    std::vector<std::uint64_t> old;
    old.swap(slots_);
    reset(slots_, 2 * old.size());
    for (const std::uint64_t v : old)
      if (v != kEmpty) place(slots_, v);
  }
  std::vector<std::uint64_t> slots_;
  std::size_t size_ = 0;
  int bits_ = 0;
};

/// One scan into the tree (buildOccupancyMap); returns whether rays were cast. With kCount,
/// `free_leaves` receives the free cells counted and not kept (see FreeSpace).
bool insertScan(octomap::OcTree* tree, const PointCloud& cloud,
                const std::optional<Vec3>& sensor_origin, const OctomapOptions& opt,
                const RayClip* clip, FreeSpace free, std::size_t* free_leaves) {
  const PclCloud& pts = cloud.impl().pcl();
  const bool carve = free != FreeSpace::kNone;
  const bool ray = opt.ray_casting && sensor_origin.has_value() && carve;
  const bool in_range_only =
      opt.ray_casting && sensor_origin.has_value() && !carve && opt.max_range > 0.0;
  const octomap::point3d origin(ray ? static_cast<float>(sensor_origin->x) : 0.f,
                                ray ? static_cast<float>(sensor_origin->y) : 0.f,
                                ray ? static_cast<float>(sensor_origin->z) : 0.f);
  if (ray && !clip) {
    octomap::Pointcloud scan;
    scan.reserve(pts.size());
    for (const pcl::PointXYZ& p : pts) scan.push_back(p.x, p.y, p.z);
    tree->insertPointCloud(scan, origin, opt.max_range > 0.0 ? opt.max_range : -1.0,
                           /*lazy_eval=*/true, /*discretize=*/true);
    tree->updateInnerOccupancy();
  } else if (ray) {
    // As insertPointCloud (free cells of every ray, minus the scan's endpoints, then the
    // endpoints as hits), with each ray starting where it enters the cropped corridor: free
    // space outside the corridor cannot change the slice.
    // Several planes: the box (in the frame of a +x plane through the CoM) around them all.
    std::optional<PushPlane> x_plane;
    Corridor box{};
    if (clip->region && clip->region->planes.size() > 1) {
      const FilterOptions& f = *clip->filter;
      const double m = f.crop_margin;
      const double wide =
          *std::max_element(clip->region->half_widths.begin(), clip->region->half_widths.end());
      const double ext = std::hypot(std::max(f.crop_radius, f.crop_behind) + m, wide + m);
      x_plane = PushPlane::make(clip->region->planes.front().com(), {1.0, 0.0, 0.0});
      box = {-ext, ext, ext, -f.crop_depth - m, m};
    } else {
      box = corridorOf(*clip->filter, *clip->slice);
    }
    const PushPlane& plane = x_plane ? *x_plane : *clip->plane;
    auto toPlane = [&](double x, double y, double z, double out[3]) {
      out[0] = plane.s(x, y), out[1] = plane.lateral(x, y), out[2] = z - plane.com().z;
    };
    double o[3];
    toPlane(origin.x(), origin.y(), origin.z(), o);
    // The cells as packed keys in flat hash sets (octomap's KeySet allocates a node per
    // cell, some 100 cells per ray). Each cell is updated once, free ones first, as
    // insertPointCloud does: the order among them does not change the tree.
    FlatKeySet free_cells(pts.size() * 16), occupied_cells(pts.size());
    octomap::KeyRay keys;
    for (const pcl::PointXYZ& p : pts) {
      octomap::point3d end(p.x, p.y, p.z);
      bool hit = true;
      if (opt.max_range > 0.0 && (end - origin).norm() > opt.max_range) {
        end = origin + (end - origin).normalized() * static_cast<float>(opt.max_range);
        hit = false;
      }
      double e[3];
      toPlane(end.x(), end.y(), end.z(), e);
      const double t = entryParameter(o, e, box);
      const octomap::point3d start = origin + (end - origin) * static_cast<float>(t);
      if (tree->computeRayKeys(start, end, keys))
        for (const octomap::OcTreeKey& k : keys) free_cells.insert(k);
      octomap::OcTreeKey k;
      if (hit && tree->coordToKeyChecked(end, k)) occupied_cells.insert(k);
    }
    // Counted only: every free cell would be a leaf of its own (each is updated once,
    // nothing is pruned), and none can change an occupied one.
    std::size_t counted = 0;
    const bool keep = free == FreeSpace::kCarve;
    free_cells.forEach([&](const octomap::OcTreeKey& k) {
      if (occupied_cells.contains(k)) return;
      if (keep)
        tree->updateNode(k, false, /*lazy_eval=*/true);
      else
        ++counted;
    });
    if (free_leaves) *free_leaves = counted;
    occupied_cells.forEach([&](const octomap::OcTreeKey& k) { tree->updateNode(k, true, true); });
    tree->updateInnerOccupancy();
  } else if (in_range_only) {
    // The voxels ray casting would make occupied: the endpoints within max_range, once each.
    const octomap::point3d o(static_cast<float>(sensor_origin->x),
                             static_cast<float>(sensor_origin->y),
                             static_cast<float>(sensor_origin->z));
    octomap::KeySet occupied_cells;
    for (const pcl::PointXYZ& p : pts) {
      const octomap::point3d end(p.x, p.y, p.z);
      octomap::OcTreeKey k;
      if ((end - o).norm() <= opt.max_range && tree->coordToKeyChecked(end, k))
        occupied_cells.insert(k);
    }
    for (const octomap::OcTreeKey& k : occupied_cells) tree->updateNode(k, true, true);
    tree->updateInnerOccupancy();
  } else {
    for (const pcl::PointXYZ& p : pts) tree->updateNode(p.x, p.y, p.z, true, /*lazy_eval=*/true);
    tree->updateInnerOccupancy();
  }
  return ray;
}

}  // namespace

PointCloud concatenate(const std::vector<PointCloud>& clouds) {
  PclCloud::Ptr out(new PclCloud);
  std::size_t n = 0;
  for (const PointCloud& c : clouds) n += c.size();
  out->reserve(n);
  for (const PointCloud& c : clouds)
    c.impl().forEachChunk([&](const pcl::PointXYZ* p, std::size_t k, std::size_t) {
      out->insert(out->end(), p, p + k);
    });
  out->width = static_cast<std::uint32_t>(out->size());
  out->height = 1;
  out->is_dense = false;
  return wrap(out);
}

OccupancyMap buildOccupancyMap(const std::vector<Scan>& scans, const OctomapOptions& opt,
                               bool* ray_cast_used, const RayClip* clip, FreeSpace free,
                               std::size_t* leaves) {
  auto tree = std::make_unique<octomap::OcTree>(opt.resolution);
  tree->setProbHit(opt.prob_hit);
  tree->setProbMiss(opt.prob_miss);
  tree->setClampingThresMin(opt.clamping_min);
  tree->setClampingThresMax(opt.clamping_max);
  // Free space is only counted for one scan with clipped rays; else it is carved.
  if (free == FreeSpace::kCount && (scans.size() != 1 || !clip)) free = FreeSpace::kCarve;
  bool ray = false;
  std::size_t counted = 0;
  for (const Scan& scan : scans)
    ray = insertScan(tree.get(), *scan.cloud, scan.origin, opt, clip, free, &counted);
  if (ray_cast_used) *ray_cast_used = ray;
  if (leaves) *leaves = tree->getNumLeafNodes() + counted;
  return wrap(std::move(tree));
}

OccupancyMap buildOccupancyMap(const PointCloud& cloud, const std::optional<Vec3>& sensor_origin,
                               const OctomapOptions& opt, bool* ray_cast_used, const RayClip* clip,
                               FreeSpace free, std::size_t* leaves) {
  return buildOccupancyMap(std::vector<Scan>{{&cloud, sensor_origin}}, opt, ray_cast_used, clip,
                           free, leaves);
}

OccupiedLeaves occupiedLeaves(const OccupancyMap& map) {
  const octomap::OcTree& tree = *map.impl().tree;
  OccupiedLeaves out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    out.leaves.push_back({c.x(), c.y(), c.z(), it.getSize()});
  }
  return out;
}

std::vector<PointCloud> planeStrips(const PointCloud& cloud, const std::vector<PushPlane>& planes,
                                    const std::vector<double>& half_widths) {
  std::vector<PclCloud::Ptr> strips;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    strips.emplace_back(new PclCloud);
    strips.back()->reserve(cloud.size() / planes.size() + 16);
  }
  if (!planes.empty()) {
    const PlaneFan fan(planes);
    const double widest = *std::max_element(half_widths.begin(), half_widths.end());
    for (const pcl::PointXYZ& p : cloud.impl().pcl())
      fan.candidates(p.x, p.y, widest, [&](std::size_t i) {
        if (std::fabs(planes[i].lateral(p.x, p.y)) <= half_widths[i]) strips[i]->push_back(p);
      });
  }
  std::vector<PointCloud> out;
  for (PclCloud::Ptr& c : strips) out.push_back(wrap(c));
  return out;
}

terrain2d::HeightProfile sliceProfile(const OccupancyMap& map, const PointCloud* points,
                                      const PushPlane& plane, const FilterOptions& f,
                                      const SliceOptions& slice, const OccupiedLeaves* leaves) {
  const octomap::OcTree& tree = *map.impl().tree;
  const double res = tree.getResolution();
  const double step = slice.step;
  const std::pair<long, long> bins = binRange(f, slice);
  const long kmin = bins.first, kmax = bins.second;
  const std::size_t nbins = static_cast<std::size_t>(kmax - kmin + 1);
  std::vector<double> top(nbins, kNegInf);
  const double z_hi = plane.com().z;
  const double z_lo = plane.com().z - f.crop_depth;
  // A voxel's footprint reaches r beyond its centre along and across the plane.
  const double r = 0.5 * res * (std::fabs(plane.dx()) + std::fabs(plane.dy())) + 1e-6;
  const double hw = slice.half_width;

  // Axis-aligned box around the strip, for the leaf iterator.
  double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
  for (double s : {-f.crop_behind - res, f.crop_radius + res}) {
    for (double l : {-hw - res, hw + res}) {
      const double x = plane.com().x + s * plane.dx() - l * plane.dy();
      const double y = plane.com().y + s * plane.dy() + l * plane.dx();
      min_x = std::min(min_x, x), max_x = std::max(max_x, x);
      min_y = std::min(min_y, y), max_y = std::max(max_y, y);
    }
  }
  const octomap::point3d bmin(static_cast<float>(min_x), static_cast<float>(min_y),
                              static_cast<float>(z_lo));
  const octomap::point3d bmax(static_cast<float>(max_x), static_cast<float>(max_y),
                              static_cast<float>(z_hi));
  // Occupied voxels overlapping the strip, per bin (a voxel overlaps the bins its footprint
  // reaches). Only voxels centred inside the slice range count, so that a cropped and an
  // uncropped cloud give the same profile.
  struct Voxel {
    long k;
    double x, y, z;
  };
  std::vector<Voxel> voxels;
  auto visit = [&](double cx, double cy, double cz) {
    if (cz > z_hi || cz < z_lo) return;
    if (std::fabs(plane.lateral(cx, cy)) > hw + r) return;
    const double s = plane.s(cx, cy);
    if (s < -f.crop_behind || s > f.crop_radius) return;
    const long k0 = std::max(kmin, static_cast<long>(std::ceil((s - r) / step)));
    const long k1 = std::min(kmax, static_cast<long>(std::floor((s + r) / step)));
    for (long k = k0; k <= k1; ++k) voxels.push_back({k, cx, cy, cz});
  };
  auto leaf = [&](const octomap::point3d& c, double size) {
    if (size < 1.5 * res) {
      visit(c.x(), c.y(), c.z());
      return;
    }
    // A pruned leaf: visit its voxels of the map resolution, those inside the strip's box
    // only (a leaf of a coarse level spans up to 2^15 voxels a side).
    const long n = std::lround(size / res);
    const double o = -0.5 * size + 0.5 * res;
    auto range = [&](double centre, double lo, double hi) {
      const double first = centre + o;
      const long a = std::max(0L, static_cast<long>(std::floor((lo - res - first) / res)));
      const long b = std::min(n - 1, static_cast<long>(std::ceil((hi + res - first) / res)));
      return std::make_pair(a, b);
    };
    const auto [i0, i1] = range(c.x(), min_x, max_x);
    const auto [j0, j1] = range(c.y(), min_y, max_y);
    const auto [m0, m1] = range(c.z(), z_lo, z_hi);
    for (long i = i0; i <= i1; ++i)
      for (long j = j0; j <= j1; ++j)
        for (long m = m0; m <= m1; ++m)
          visit(c.x() + o + static_cast<double>(i) * res, c.y() + o + static_cast<double>(j) * res,
                c.z() + o + static_cast<double>(m) * res);
  };
  if (leaves) {
    // The same voxels in the same order: every voxel visit() keeps lies inside the box.
    for (const OccupiedLeaves::Leaf& l : leaves->leaves)
      leaf(octomap::point3d(l.x, l.y, l.z), l.size);
  } else {
    for (auto it = tree.begin_leafs_bbx(bmin, bmax), end = tree.end_leafs_bbx(); it != end; ++it)
      if (tree.isNodeOccupied(*it)) leaf(it.getCoordinate(), it.getSize());
  }
  // The top of each bin: its highest voxel, unless that voxel is a speckle (no occupied
  // neighbour among its 26) floating above other occupied voxels of the bin, such as a
  // spurious mid-air return over the ground; then the next one down.
  auto isolated = [&](const Voxel& v) {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (!dx && !dy && !dz) continue;
          const octomap::OcTreeNode* nb =
              tree.search(v.x + dx * res, v.y + dy * res, v.z + dz * res);
          if (nb && tree.isNodeOccupied(nb)) return false;
        }
    return true;
  };
  std::sort(voxels.begin(), voxels.end(),
            [](const Voxel& a, const Voxel& b) { return a.k != b.k ? a.k < b.k : a.z > b.z; });
  for (std::size_t i = 0; i < voxels.size();) {
    std::size_t j = i;
    while (j < voxels.size() && voxels[j].k == voxels[i].k) ++j;
    std::size_t pick = i;
    while (pick + 1 < j && voxels[pick + 1].z < voxels[pick].z - 0.5 * res &&
           isolated(voxels[pick]))
      ++pick;
    top[static_cast<std::size_t>(voxels[i].k - kmin)] = voxels[pick].z;
    i = j;
  }

  // The strip's points (s, z), sorted by s, in one pass: they refine each bin's height to the
  // median of the points in its top voxel layer, and place the steps and surface ends.
  std::vector<double> z(top);
  std::vector<capture::Point2> strip;
  if (points) {
    const double s_lo = -f.crop_behind - step, s_hi = f.crop_radius + step;
    strip.reserve(points->size() / 4);
    for (const pcl::PointXYZ& p : points->impl().pcl()) {
      if (p.z < z_lo - res || p.z > z_hi + res) continue;
      if (std::fabs(plane.lateral(p.x, p.y)) > hw) continue;
      const double s = plane.s(p.x, p.y);
      if (s < s_lo || s > s_hi) continue;
      strip.push_back({s, p.z});
    }
    std::sort(strip.begin(), strip.end(),
              [](const capture::Point2& a, const capture::Point2& b) { return a.x < b.x; });
    // A bin's points are contiguous: k = round(s / step) grows with s.
    std::vector<double> layer;
    std::vector<char> refined(nbins, 0);
    auto median = [&](std::size_t k) {
      std::sort(layer.begin(), layer.end());
      const std::size_t n = layer.size();
      z[k] = (n % 2) ? layer[n / 2] : 0.5 * (layer[n / 2 - 1] + layer[n / 2]);
      refined[k] = 1;
    };
    for (std::size_t i = 0; i < strip.size();) {
      const long k = std::lround(strip[i].x / step);
      std::size_t j = i;
      while (j < strip.size() && std::lround(strip[j].x / step) == k) ++j;
      if (k >= kmin && k <= kmax) {
        const double t = top[static_cast<std::size_t>(k - kmin)];
        layer.clear();
        if (t != kNegInf)
          for (std::size_t q = i; q < j; ++q)
            if (strip[q].z >= t - res && strip[q].z <= t + res) layer.push_back(strip[q].z);
        if (!layer.empty()) median(static_cast<std::size_t>(k - kmin));
      }
      i = j;
    }
    // A bin that only a voxel's footprint reaches (a sparse cloud: a lidar ring in the next
    // bin) takes the points of that footprint, not the voxel's centre (up to half a voxel off).
    for (long k = kmin; k <= kmax; ++k) {
      const std::size_t b = static_cast<std::size_t>(k - kmin);
      const double t = top[b];
      if (t == kNegInf || refined[b]) continue;
      const double lo = static_cast<double>(k) * step - r - 0.5 * step;
      const double hi = static_cast<double>(k) * step + r + 0.5 * step;
      layer.clear();
      for (auto it = std::lower_bound(strip.begin(), strip.end(), lo,
                                      [](const capture::Point2&q, double v) { return q.x < v; });
           it != strip.end() && it->x <= hi; ++it)
        if (it->z >= t - res && it->z <= t + res) layer.push_back(it->z);
      if (!layer.empty()) median(b);
    }
    // The edges use the points from crop_depth below the CoM up to it.
    if (slice.edges) {
      strip.erase(
          std::remove_if(strip.begin(), strip.end(),
                         [&](const capture::Point2& q) { return q.z < z_lo || q.z > z_hi; }),
          strip.end());
    } else {
      strip.clear();
    }
  }
  std::vector<capture::Point2> observed;
  for (long k = kmin; k <= kmax; ++k) {
    const double zk = z[static_cast<std::size_t>(k - kmin)];
    if (zk != kNegInf) observed.push_back({static_cast<double>(k) * step, zk});
  }
  EdgeParams ep;
  ep.step = step;
  ep.resolution = res;
  ep.max_gap = slice.max_gap;
  ep.min_height = slice.edge_min_height;
  ep.s_min = static_cast<double>(kmin) * step;
  ep.s_max = static_cast<double>(kmax) * step;
  terrain2d::HeightProfile profile = refineEdges(observed, strip, ep);
  return profile;
}

}  // namespace footholds::perception

namespace footholds::perception {

std::vector<RaySegment> stripRays(const std::vector<Scan>& scans, const PushPlane& plane,
                                  double half_width) {
  std::vector<RaySegment> out;
  for (const Scan& scan : scans) {
    if (!scan.cloud || !scan.origin) continue;
    const Vec3& o = *scan.origin;
    const double so = plane.s(o.x, o.y), lo = plane.lateral(o.x, o.y), zo = o.z;
    out.reserve(out.size() + scan.cloud->size());
    for (const pcl::PointXYZ& q : scan.cloud->impl().pcl()) {
      const double lp = plane.lateral(q.x, q.y);
      // The ray's parameters t in [0, 1] where |lateral| <= half_width.
      double t0 = 0.0, t1 = 1.0;
      if (lp != lo) {
        const double ta = (-half_width - lo) / (lp - lo), tb = (half_width - lo) / (lp - lo);
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
      } else if (std::fabs(lo) > half_width) {
        continue;
      }
      if (!(t0 < t1)) continue;
      const double sp = plane.s(q.x, q.y), zp = q.z;
      out.push_back(
          {so + t0 * (sp - so), zo + t0 * (zp - zo), so + t1 * (sp - so), zo + t1 * (zp - zo)});
    }
  }
  return out;
}

}  // namespace footholds::perception
