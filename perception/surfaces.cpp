#include "perception/surfaces.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include "common/error.h"

namespace footholds::perception {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
/// Points a layer needs for its plane to be fitted (fewer: taken as level).
constexpr std::size_t kFitPoints = 6;
/// A layer whose points spread from their plane by more than this many bands is thick.
constexpr double kThickBands = 1.5;
/// A thick layer is a wall when the points at its heights in the 3 x 3 columns around form a
/// line from above whose across spread is at most this share of its along spread (standard
/// deviations), and thin across.
constexpr double kWallAspect = 0.25;
/// A wall's returns continue it up to this far above its highest kept return [m].
constexpr double kWallGap = 0.05;
/// Sub-cells of a column that measure how much of it a layer covers (per area density).
constexpr double kSubCell = 0.01;
/// Tops tilted less than this [deg] are taken as level for their incidence.
constexpr double kLevelTilt = 25.0;
/// The least cosine of an incidence (a grazing line of sight).
constexpr double kMinCos = 0.005;

struct Entry {
  std::int64_t column;
  float z;
  std::uint32_t index;
};

/// A layer of one column: a chain of dense bands, with the points within a band of them.
struct Layer {
  std::vector<std::uint32_t> members;
  double z_lo = 0.0, z_hi = 0.0;
  // Set by describe().
  double cx = 0.0, cy = 0.0, cz = 0.0;
  double nx = 0.0, ny = 0.0, nz = 1.0;  ///< upward normal of its plane (level when unfit)
  bool fitted = false, thick = false, top = true;
  bool wall = false;     ///< judged as a vertical plane (nz = 0), not a height field
  double density = 0.0;  ///< points per occupied sub-cell
};

/// A layer's centroid and density; its plane z = a + b x + c y (least squares about the
/// centroid) when its points span one, and its thickness: the robust spread of the residuals.
void describe(Layer& l, const std::vector<Point3f>& pts, const SurfaceOptions& o) {
  const double n = static_cast<double>(l.members.size());
  double sx = 0, sy = 0, sz = 0;
  std::vector<std::int64_t> cells;
  cells.reserve(l.members.size());
  for (const std::uint32_t i : l.members) {
    sx += pts[i].x, sy += pts[i].y, sz += pts[i].z;
    cells.push_back(static_cast<std::int64_t>(std::floor(pts[i].x / kSubCell)) * 1000003 +
                    static_cast<std::int64_t>(std::floor(pts[i].y / kSubCell)));
  }
  std::sort(cells.begin(), cells.end());
  const auto occupied = std::unique(cells.begin(), cells.end()) - cells.begin();
  l.cx = sx / n, l.cy = sy / n, l.cz = sz / n;
  l.density = n / static_cast<double>(occupied);
  if (l.members.size() < kFitPoints) return;
  double xx = 0, xy = 0, yy = 0, xz = 0, yz = 0;
  for (const std::uint32_t i : l.members) {
    const double dx = pts[i].x - l.cx, dy = pts[i].y - l.cy, dz = pts[i].z - l.cz;
    xx += dx * dx, xy += dx * dy, yy += dy * dy, xz += dx * dz, yz += dy * dz;
  }
  const double det = xx * yy - xy * xy;
  // Points along a line (one scan line through the column) fit no plane: their range noise
  // would tilt it along the lines of sight. Both spreads across the column must exceed a
  // tenth of it.
  const double half = 0.5 * (xx + yy), dev = std::sqrt(0.25 * (xx - yy) * (xx - yy) + xy * xy);
  const double narrow = (half - dev) / n;  // the smaller variance of the points' footprint
  if (!(det > 0.0) || !(narrow >= 0.01 * o.column * o.column)) return;
  const double b = (xz * yy - yz * xy) / det, c = (yz * xx - xz * xy) / det;
  std::vector<double> res;
  res.reserve(l.members.size());
  for (const std::uint32_t i : l.members)
    res.push_back(std::fabs(pts[i].z - l.cz - b * (pts[i].x - l.cx) - c * (pts[i].y - l.cy)));
  std::nth_element(res.begin(), res.begin() + static_cast<long>(res.size() / 2), res.end());
  const double sigma = 1.4826 * res[res.size() / 2] / std::sqrt(1.0 + b * b + c * c);
  const double norm = std::sqrt(1.0 + b * b + c * c);
  l.fitted = true;
  l.nx = -b / norm, l.ny = -c / norm, l.nz = 1.0 / norm;
  l.thick = sigma > kThickBands * o.band;
  l.top = std::acos(std::min(1.0, l.nz)) <= o.max_top_tilt * kDegToRad;
  if (l.thick) l.nx = l.ny = 0.0, l.nz = 1.0, l.top = true;
}

/// Whether the sensor sees the layer's plane from its upper side.
bool faces(const Layer& l, const Vec3& o) {
  return (l.cx - o.x) * l.nx + (l.cy - o.y) * l.ny + (l.cz - o.z) * l.nz < 0.0;
}

/// The cosine of the incidence of the line of sight from `o` on the layer, and the range
/// (a top tilted less than kLevelTilt is taken as level: a fitted normal is noisy where the
/// incidence grazes).
std::pair<double, double> incidence(const Layer& l, const Vec3& o) {
  const double dx = l.cx - o.x, dy = l.cy - o.y, dz = l.cz - o.z;
  const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!(r > 0.0)) return {1.0, 0.0};
  const bool level = !l.fitted || l.nz >= std::cos(kLevelTilt * kDegToRad);
  const double dot = level ? dz : dx * l.nx + dy * l.ny + dz * l.nz;
  return {std::max(std::fabs(dot) / r, kMinCos), r};
}

/// How many points layer l returns against what a real surface would at its range and
/// incidence, measured against the surface beneath it in the same column: a surface's returns
/// per area go as cos(incidence) / range^2 for a given angular resolution (1: as a real
/// surface covering the column). A layer seen at a grazing incidence over a surface seen
/// clearly gives infinity: at such incidence a real top returns almost nothing, and the
/// sensor's low-signal returns dominate.
double densityRatio(const Layer& l, const Layer& support, const Vec3& o,
                    const SurfaceOptions& opt) {
  const auto [cl, rl] = incidence(l, o);
  const auto [cs, rs] = incidence(support, o);
  if (!(rs > 0.0)) return 1.0;
  if (cl < std::cos(opt.grazing_angle * kDegToRad) && cs > 2.0 * cl) return 1e300;
  return static_cast<double>(l.members.size()) / static_cast<double>(support.members.size()) *
         (rl * rl) / (rs * rs) * (cs / cl);
}

}  // namespace

void SurfaceOptions::validate() const {
  auto check = [](bool ok, const char* key, double v, const char* range) {
    if (!ok)
      throw Error(ErrorKind::kUsage, std::string("perception.") + key + " must be " + range +
                                         " (got " + std::to_string(v) + ")");
  };
  check(column >= 0.005 && column <= 1.0, "surface_column", column, "in [0.005, 1] m");
  check(band >= 0.001 && band <= 0.2, "surface_band", band, "in [0.001, 0.2] m");
  check(min_points >= 1 && min_points <= 1000, "surface_min_points", min_points, "in [1, 1000]");
  check(core_ratio >= 0.0 && core_ratio <= 1.0, "surface_core_ratio", core_ratio, "in [0, 1]");
  check(layer_ratio >= 0.0 && layer_ratio <= 1.0, "surface_layer_ratio", layer_ratio, "in [0, 1]");
  check(sparse_ratio >= 0.0 && sparse_ratio <= 1.0, "surface_sparse_ratio", sparse_ratio,
        "in [0, 1]");
  check(ghost_ratio >= 1.0 && ghost_ratio <= 1000.0, "surface_ghost_ratio", ghost_ratio,
        "in [1, 1000]");
  check(grazing_angle >= 45.0 && grazing_angle <= 90.0, "surface_grazing_angle", grazing_angle,
        "in [45, 90] deg");
  check(max_unseen_share >= 0.0 && max_unseen_share <= 1.0, "surface_max_unseen_share",
        max_unseen_share, "in [0, 1]");
  check(max_top_tilt >= 0.0 && max_top_tilt <= 90.0, "surface_max_top_tilt", max_top_tilt,
        "in [0, 90] deg");
}

namespace {

/// One column's points (a range of the sorted entries) and its layers.
struct Column {
  std::int64_t key = 0;
  std::size_t a = 0, b = 0;
  std::vector<Layer> layers;
  std::vector<int> layer_of;  ///< per point of the column: its layer, or -1
};

constexpr std::int64_t kColumnStride = 4194304;  // iy's range in a packed column key
constexpr double kColumnRange = 1048576.0;       // |ix|, |iy| below this: keys never collide

/// The layers of a column: chains of dense bands at most a band apart; other points within a
/// band of a chain belong to its layer.
void layerColumn(Column& col, const std::vector<Entry>& e, const std::vector<Point3f>& pts,
                 const SurfaceOptions& o, std::vector<std::size_t>& count) {
  const auto band = static_cast<float>(o.band);
  const std::size_t a = col.a, m = col.b - col.a;
  // The points of each one's band (two pointers over the sorted heights).
  count.assign(m, 0);
  std::size_t lo = 0, hi = 0, densest = 0;
  for (std::size_t i = 0; i < m; ++i) {
    while (e[a + lo].z < e[a + i].z - band) ++lo;
    while (hi < m && e[a + hi].z <= e[a + i].z + band) ++hi;
    count[i] = hi - lo;
    densest = std::max(densest, count[i]);
  }
  const auto core_min = std::max<std::size_t>(
      static_cast<std::size_t>(o.min_points),
      static_cast<std::size_t>(std::ceil(o.core_ratio * static_cast<double>(densest))));
  std::vector<Layer>& layers = col.layers;
  col.layer_of.assign(m, -1);
  double last_core = -1e300;
  for (std::size_t i = 0; i < m; ++i) {
    if (count[i] < core_min) continue;
    if (layers.empty() || e[a + i].z - last_core > band) {
      layers.emplace_back();
      layers.back().z_lo = e[a + i].z;
    }
    layers.back().z_hi = e[a + i].z;
    last_core = e[a + i].z;
    col.layer_of[i] = static_cast<int>(layers.size()) - 1;
  }
  for (std::size_t i = 0, k = 0; i < m; ++i) {
    if (col.layer_of[i] < 0) {
      while (k + 1 < layers.size() && layers[k].z_hi + band < e[a + i].z) ++k;
      for (std::size_t q = (k > 0 ? k - 1 : 0); q < std::min(layers.size(), k + 2); ++q)
        if (e[a + i].z >= layers[q].z_lo - band && e[a + i].z <= layers[q].z_hi + band) {
          col.layer_of[i] = static_cast<int>(q);
          break;
        }
    }
    if (col.layer_of[i] >= 0)
      layers[static_cast<std::size_t>(col.layer_of[i])].members.push_back(e[a + i].index);
  }
  for (Layer& l : layers) describe(l, pts, o);
}

/// judgeSurfaces for one origin (or none); `unseen_layers`: the points of surfaces (layers,
/// not spread returns) found facing away from the origin with nothing beneath them.
std::vector<SurfaceVerdict> judge(const std::vector<Point3f>& pts,
                                  const std::optional<Vec3>& origin, const SurfaceOptions& o,
                                  SurfaceCounts& c, std::size_t& unseen_layers) {
  std::vector<SurfaceVerdict> out(pts.size(), SurfaceVerdict::kKept);
  unseen_layers = 0;
  std::vector<Entry> e;
  e.reserve(pts.size());
  for (std::uint32_t i = 0; i < pts.size(); ++i) {
    const Point3f& p = pts[i];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
    // Columns within +-2^20 cells of the origin (tens of km): farther points are not judged.
    const double fx = std::floor(p.x / o.column), fy = std::floor(p.y / o.column);
    if (!(std::fabs(fx) < kColumnRange && std::fabs(fy) < kColumnRange)) continue;
    e.push_back(
        {static_cast<std::int64_t>(fx) * kColumnStride + static_cast<std::int64_t>(fy), p.z, i});
  }
  std::sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) {
    return a.column != b.column ? a.column < b.column : a.z < b.z;
  });
  const auto band = static_cast<float>(o.band);
  // Pass 1: every column's layers.
  std::vector<Column> cols;
  std::vector<std::size_t> count;
  for (std::size_t a = 0; a < e.size();) {
    std::size_t b = a;
    while (b < e.size() && e[b].column == e[a].column) ++b;
    cols.emplace_back();
    cols.back().key = e[a].column, cols.back().a = a, cols.back().b = b;
    layerColumn(cols.back(), e, pts, o, count);
    a = b;
  }
  // The sensor's returns per column at unit range and normal incidence, from the thin
  // surfaces it saw well (their median).
  double k_sensor = 0.0;
  if (origin) {
    std::vector<double> ks;
    for (const Column& col : cols)
      for (const Layer& l : col.layers) {
        if (!l.fitted || l.thick || l.members.size() < kFitPoints * 2) continue;
        const auto [cl, rl] = incidence(l, *origin);
        if (cl < 0.2) continue;
        ks.push_back(static_cast<double>(l.members.size()) * rl * rl / cl);
      }
    if (ks.size() >= 10) {
      std::nth_element(ks.begin(), ks.begin() + static_cast<long>(ks.size() / 2), ks.end());
      k_sensor = ks[ks.size() / 2];
    }
  }
  // The returns a real top covering a column would give at world (x, y, z) seen from the
  // origin (0 when unknown).
  auto expected = [&](double x, double y, double z) {
    if (k_sensor <= 0.0) return 0.0;
    const double dx = x - origin->x, dy = y - origin->y, dz = z - origin->z;
    const double r2 = dx * dx + dy * dy + dz * dz;
    if (!(r2 > 0.0)) return 0.0;
    return k_sensor * std::max(std::fabs(dz) / std::sqrt(r2), kMinCos) / r2;
  };
  // The columns of the 3 x 3 around each column that hold points, by index (-1: none), in
  // the order dx = -1, 0, 1, then dy = -1, 0, 1 (the centre fifth): found once, read often.
  std::vector<std::array<int, 9>> around_of(cols.size());
  for (std::size_t ci = 0; ci < cols.size(); ++ci) {
    int n = 0;
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy, ++n) {
        const std::int64_t k = cols[ci].key + dx * kColumnStride + dy;
        const auto it = std::lower_bound(cols.begin(), cols.end(), k,
                                         [](const Column& c, std::int64_t v) { return c.key < v; });
        around_of[ci][static_cast<std::size_t>(n)] =
            it != cols.end() && it->key == k ? static_cast<int>(it - cols.begin()) : -1;
      }
  }
  // Calls fn(column) for each column of the 3 x 3 around column `ci` that holds points (fn
  // returns true to stop); `self` says whether the centre column counts.
  auto eachAround = [&](std::size_t ci, bool self, auto&& fn) {
    for (std::size_t n = 0; n < 9; ++n) {
      if (!self && n == 4) continue;
      const int c = around_of[ci][n];
      if (c >= 0 && fn(cols[static_cast<std::size_t>(c)])) return;
    }
  };
  // Whether a neighbouring column holds a layer reaching height z (a surface that continues
  // into this column: its edge, a sliver of it): thin, as dense as a real surface there, and
  // not seen at a grazing incidence.
  const double grazing_cos = std::cos(o.grazing_angle * kDegToRad);
  auto neighbourAt = [&](std::size_t ci, double z) {
    bool found = false;
    eachAround(ci, false, [&](const Column& c) {
      for (const Layer& l : c.layers)
        found = found || (!l.thick && l.members.size() >= kFitPoints && z >= l.z_lo - 2.0 * band &&
                          z <= l.z_hi + 2.0 * band &&
                          static_cast<double>(l.members.size()) >=
                              o.sparse_ratio * expected(l.cx, l.cy, l.cz) &&
                          (!origin || incidence(l, *origin).first >= grazing_cos));
      return found;
    });
    return found;
  };
  // The first entry of a column at height z0 or above (its entries are sorted by height).
  auto firstAt = [&](const Column& c, double z0) {
    return static_cast<std::size_t>(
        std::lower_bound(e.begin() + static_cast<long>(c.a), e.begin() + static_cast<long>(c.b), z0,
                         [](const Entry& en, double v) { return en.z < v; }) -
        e.begin());
  };
  // Points of the 3 x 3 columns around a column with heights in [z0, z1].
  auto around = [&](std::size_t ci, double z0, double z1) {
    std::size_t n = 0;
    eachAround(ci, true, [&](const Column& c) {
      const auto hi =
          std::upper_bound(e.begin() + static_cast<long>(c.a), e.begin() + static_cast<long>(c.b),
                           z1, [](double v, const Entry& en) { return v < en.z; });
      n += static_cast<std::size_t>(hi - e.begin()) - firstAt(c, z0);
      return false;
    });
    return n;
  };
  // A thick layer of a column may be a wall (no height field): the points at its heights in
  // the 3 x 3 columns around make a line from above, thin across. Returns spread through the
  // volume cover the footprint both ways. Gives the wall's horizontal normal.
  std::vector<std::uint32_t> near_points;
  auto wallNormal = [&](std::size_t ci,
                        const Layer& l) -> std::optional<std::pair<double, double>> {
    near_points.clear();
    eachAround(ci, true, [&](const Column& c) {
      for (std::size_t k = firstAt(c, l.z_lo); k < c.b && e[k].z <= l.z_hi; ++k)
        near_points.push_back(e[k].index);
      return false;
    });
    if (near_points.size() < 2 * kFitPoints) return std::nullopt;
    double mx = 0.0, my = 0.0;
    for (const std::uint32_t i : near_points) mx += pts[i].x, my += pts[i].y;
    mx /= static_cast<double>(near_points.size()), my /= static_cast<double>(near_points.size());
    double xx = 0.0, xy = 0.0, yy = 0.0;
    for (const std::uint32_t i : near_points) {
      const double dx = pts[i].x - mx, dy = pts[i].y - my;
      xx += dx * dx, xy += dx * dy, yy += dy * dy;
    }
    const double half = 0.5 * (xx + yy), dev = std::sqrt(0.25 * (xx - yy) * (xx - yy) + xy * xy);
    if (!(half - dev <= kWallAspect * kWallAspect * (half + dev))) return std::nullopt;
    // The axis of least spread: the wall's normal.
    const double lambda = half - dev;
    double wx = xy, wy = lambda - xx;
    if (std::fabs(xx - lambda) < std::fabs(yy - lambda)) wx = lambda - yy, wy = xy;
    const double wn = std::hypot(wx, wy);
    if (!(wn > 0.0)) return std::nullopt;
    wx /= wn, wy /= wn;
    std::vector<double> across;
    across.reserve(near_points.size());
    for (const std::uint32_t i : near_points)
      across.push_back(std::fabs((pts[i].x - mx) * wx + (pts[i].y - my) * wy));
    std::nth_element(across.begin(), across.begin() + static_cast<long>(across.size() / 2),
                     across.end());
    if (!(1.4826 * across[across.size() / 2] <= kThickBands * o.band)) return std::nullopt;
    return std::make_pair(wx, wy);
  };
  // Pass 2: each column judged from the bottom up; a layer against the surfaces kept beneath it.
  // (Per column, reused: a column has a few layers.)
  std::vector<SurfaceVerdict> verdict;
  std::vector<char> supported;
  std::vector<Layer> walls;
  for (std::size_t ci = 0; ci < cols.size(); ++ci) {
    const Column& col = cols[ci];
    const std::vector<Layer>& layers = col.layers;
    verdict.assign(layers.size(), SurfaceVerdict::kKept);
    supported.assign(layers.size(), 0);
    const Layer* support = nullptr;
    // Layers judged as walls (vertical planes), by index; empty for the others.
    walls.clear();
    walls.resize(layers.size());
    // The kept wall chain of the column: how high it reaches, and whether a kept surface
    // that is no wall (a tread over a riser) caps it.
    double chain_top = -1e300, chain_foot = 1e300, cap = 1e300;
    for (std::size_t q = 0; q < layers.size(); ++q) {
      // A wall (thick as a height field, or tall over a footprint too narrow to fit one) is
      // judged as its vertical plane; a layer within the plane of a wall beneath it continues
      // that wall (a wall's returns thin out with height into layers of their own).
      const Layer& raw = layers[q];
      const bool tall =
          !raw.fitted && raw.members.size() >= kFitPoints && raw.z_hi - raw.z_lo >= 3.0 * o.band;
      std::optional<std::pair<double, double>> normal;
      bool continues = false;
      if (support && support->wall && raw.members.size() >= 2 && cap == 1e300 &&
          raw.z_lo <= chain_top + kWallGap) {
        std::vector<double> across;
        for (const std::uint32_t i : raw.members)
          across.push_back(std::fabs((pts[i].x - support->cx) * support->nx +
                                     (pts[i].y - support->cy) * support->ny));
        std::sort(across.begin(), across.end());
        continues = across[across.size() * 9 / 10] <= kThickBands * o.band;
        if (continues) normal = std::make_pair(support->nx, support->ny);
      }
      if (!normal && (raw.thick || tall)) normal = wallNormal(ci, raw);
      if (normal) {
        Layer& w = walls[q];
        w = raw;
        w.thick = false, w.fitted = true, w.top = false, w.wall = true;
        w.nx = normal->first, w.ny = normal->second, w.nz = 0.0;
      }
      const Layer& l = normal ? walls[q] : raw;
      SurfaceVerdict v = SurfaceVerdict::kKept;
      bool sparse = false, ghost = false;
      if (support && origin) {
        // Against what a real surface would return there.
        const double ratio = densityRatio(l, *support, *origin, o);
        // (A sliver of a surface that continues into a neighbouring column is that surface.)
        sparse = ratio < o.sparse_ratio && !neighbourAt(ci, l.cz);
        ghost = ratio > o.ghost_ratio;
      } else if (support) {
        sparse = static_cast<double>(l.members.size()) <
                     o.layer_ratio * static_cast<double>(support->members.size()) &&
                 l.density < 2.0 * o.layer_ratio * support->density;
      } else if (origin) {
        // Nothing beneath: a few returns where a real top would give many, and no surface
        // around them at that height.
        sparse =
            static_cast<double>(l.members.size()) < o.sparse_ratio * expected(l.cx, l.cy, l.cz) &&
            !neighbourAt(ci, l.cz);
      }
      // Nothing beneath in the column, but a surface beneath it nearby: a thick layer (spread
      // returns, no surface) floating over it.
      const bool floating =
          !support && l.thick &&
          static_cast<double>(around(ci, -1e30, l.z_lo - 4.0 * band)) >= 3.0 * o.min_points;
      // A wall seen edge-on returns almost nothing: a dense layer along the lines of sight
      // is made of returns strung along the rays (haze), not of a surface.
      bool edge_on = false;
      if (origin && l.fitted && !l.top) {
        const double dx = l.cx - origin->x, dy = l.cy - origin->y, dz = l.cz - origin->z;
        const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
        edge_on = r > 0.0 && std::fabs(dx * l.nx + dy * l.ny + dz * l.nz) / r < grazing_cos;
      }
      if (continues) {
        v = SurfaceVerdict::kKept;
      } else if ((support && (l.thick || sparse || ghost)) || (!support && (sparse || floating)) ||
                 edge_on) {
        v = SurfaceVerdict::kHaze;
      } else if (origin && l.top && !faces(l, *origin)) {
        v = SurfaceVerdict::kUnseen;
      }
      verdict[q] = v;
      supported[q] = support != nullptr;
      if (v == SurfaceVerdict::kKept && l.wall) {
        chain_top = std::max(chain_top, l.z_hi);
        chain_foot = std::min(chain_foot, l.z_lo);
      } else if (v == SurfaceVerdict::kKept && l.z_lo > chain_foot) {
        cap = std::min(cap, l.z_hi);
      }
      if (v == SurfaceVerdict::kKept && (!support || l.members.size() > support->members.size()))
        support = &l;
    }
    for (std::size_t q = 0; q < layers.size(); ++q) {
      for (const std::uint32_t i : layers[q].members) out[i] = verdict[q];
      if (verdict[q] == SurfaceVerdict::kUnseen && !supported[q] && !layers[q].thick)
        unseen_layers += layers[q].members.size();
    }
    // Points of no layer: spread returns. Over a surface of the column they are not solid;
    // above the sensor they are no top it could see; where a real top would give many
    // returns and no surface around reaches their height, they are isolated ghosts.
    double lowest_kept_top = 1e300;
    for (std::size_t q = 0; q < layers.size(); ++q)
      if (verdict[q] == SurfaceVerdict::kKept)
        lowest_kept_top = std::min(lowest_kept_top, layers[q].z_hi);
    for (std::size_t i = 0; i < col.b - col.a; ++i) {
      if (col.layer_of[i] >= 0) continue;
      const Entry& en = e[col.a + i];
      const Point3f& p = pts[en.index];
      // Within the plane of a kept wall of the column, above its foot: the wall's own sparse
      // returns (it thins out with height and range).
      bool on_wall = false;
      if (en.z <= chain_top + kWallGap && en.z <= cap + band)
        for (std::size_t q = 0; q < layers.size() && !on_wall; ++q) {
          const Layer& w = walls[q];
          on_wall = w.wall && verdict[q] == SurfaceVerdict::kKept && en.z >= w.z_lo &&
                    std::fabs((p.x - w.cx) * w.nx + (p.y - w.cy) * w.ny) <= kThickBands * band;
        }
      if (on_wall) {
        chain_top = std::max(chain_top, static_cast<double>(en.z));
        continue;
      }
      const bool continues = neighbourAt(ci, en.z);  // a surface's edge, a sliver
      if (en.z > lowest_kept_top + band) {
        out[en.index] = SurfaceVerdict::kHaze;
      } else if (origin && en.z > origin->z + band) {
        out[en.index] = SurfaceVerdict::kUnseen;
      } else if (!continues) {
        // Sparse returns: a surface still when the columns around hold enough of them at
        // that height (a far, sparsely sampled top); otherwise isolated, and not solid over
        // a surface nearby or where a real top would give many more.
        const double near = static_cast<double>(around(ci, en.z - 2.0 * band, en.z + 2.0 * band));
        const double need = 3.0 * o.min_points;
        const double real = origin ? o.sparse_ratio * 9.0 * expected(p.x, p.y, p.z) : 0.0;
        if (near >= need && near >= real) continue;
        // Returns of the same column well beneath (a surface there, sparsely sampled).
        const std::size_t under = firstAt(col, en.z - 4.0 * band) - col.a;
        const bool over = under >= static_cast<std::size_t>(o.min_points);
        if (over || near < real) out[en.index] = SurfaceVerdict::kHaze;
      }
    }
  }
  c = SurfaceCounts{};
  for (const SurfaceVerdict v : out) {
    c.haze += v == SurfaceVerdict::kHaze ? 1 : 0;
    c.unseen += v == SurfaceVerdict::kUnseen ? 1 : 0;
  }
  return out;
}

}  // namespace

std::vector<SurfaceVerdict> judgeSurfaces(const std::vector<Point3f>& pts,
                                          const std::optional<Vec3>& origin,
                                          const SurfaceOptions& o, SurfaceCounts* counts) {
  SurfaceCounts c;
  if (!o.enabled || pts.empty()) {
    if (counts) *counts = c;
    return std::vector<SurfaceVerdict>(pts.size(), SurfaceVerdict::kKept);
  }
  std::size_t unseen_layers = 0;
  std::vector<SurfaceVerdict> out = judge(pts, origin, o, c, unseen_layers);
  // One scan cannot hold many solid tops facing away from its sensor: such a cloud was not
  // recorded from that origin alone (a fused map, an elevation map, a wrong --sensor-origin).
  // Then no rule that needs the origin holds.
  if (origin &&
      static_cast<double>(unseen_layers) > o.max_unseen_share * static_cast<double>(pts.size())) {
    c.origin_rejected = true;
    c.rejected_share = static_cast<double>(unseen_layers) / static_cast<double>(pts.size());
    const double share = c.rejected_share;
    out = judge(pts, std::nullopt, o, c, unseen_layers);
    c.origin_rejected = true;
    c.rejected_share = share;
  }
  if (counts) *counts = c;
  return out;
}

}  // namespace footholds::perception
