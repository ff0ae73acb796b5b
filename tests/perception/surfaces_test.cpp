// The surface rules on exact plain data (perception/surfaces.h): which layers a sensor could
// have seen as surfaces, checked against scenes built point by point.
#include "perception/surfaces.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <random>
#include <vector>

namespace footholds::perception {
namespace {

/// A level rectangle at height z (a top, solid, seen from either side).
struct Patch {
  double x0, x1, y0, y1, z;
};

/// The returns of a sensor at `o` sampling directions on a regular grid of `step_deg` (a
/// depth camera looking along +x, elevations -80 to +30 deg): each ray's nearest hit of the
/// patches, with 2 mm range noise. Returns per area then go as cos(incidence) / range^2.
std::vector<Point3f> scan(const Vec3& o, const std::vector<Patch>& patches, double step_deg,
                          std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<Point3f> out;
  const double k = 3.14159265358979323846 / 180.0;
  for (double el = -80.0; el <= 30.0; el += step_deg)
    for (double az = -40.0; az <= 40.0; az += step_deg) {
      const double d[3] = {std::cos(el * k) * std::cos(az * k), std::cos(el * k) * std::sin(az * k),
                           std::sin(el * k)};
      double best = 1e300;
      for (const Patch& q : patches) {
        if (d[2] == 0.0) continue;
        const double t = (q.z - o.z) / d[2];
        if (t <= 0.0 || t >= best) continue;
        const double x = o.x + t * d[0], y = o.y + t * d[1];
        if (x >= q.x0 && x <= q.x1 && y >= q.y0 && y <= q.y1) best = t;
      }
      if (best > 20.0) continue;
      const double t = best + noise(rng);
      out.push_back({static_cast<float>(o.x + t * d[0]), static_cast<float>(o.y + t * d[1]),
                     static_cast<float>(o.z + t * d[2])});
    }
  return out;
}

std::size_t count(const std::vector<SurfaceVerdict>& v, std::size_t from, std::size_t to,
                  SurfaceVerdict which) {
  std::size_t n = 0;
  for (std::size_t i = from; i < to; ++i) n += v[i] == which ? 1 : 0;
  return n;
}

TEST(Surfaces, SpreadReturnsOverAFloorAreHazeTheFloorStays) {
  std::mt19937_64 rng(3);
  const Vec3 o{0.0, 0.0, 1.5};
  std::vector<Point3f> p = scan(o, {{0.5, 3.0, -1.0, 1.0, 0.0}}, 0.25, rng);  // a floor
  const std::size_t floor = p.size();
  ASSERT_GT(floor, 5000u);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 600; ++i)  // haze spread 0.2-0.5 m over it
    p.push_back({static_cast<float>(1.0 + u(rng)), static_cast<float>(-0.2 + 0.4 * u(rng)),
                 static_cast<float>(0.2 + 0.3 * u(rng))});
  for (const std::optional<Vec3>& origin : {std::optional<Vec3>{}, std::optional<Vec3>{o}}) {
    SurfaceCounts c;
    const std::vector<SurfaceVerdict> v = judgeSurfaces(p, origin, SurfaceOptions{}, &c);
    // (A real surface keeps all but a few isolated returns at its far, sparse end.)
    EXPECT_GE(count(v, 0, floor, SurfaceVerdict::kKept), floor - floor / 1000)
        << origin.has_value();
    EXPECT_GE(count(v, floor, p.size(), SurfaceVerdict::kHaze), 570u) << origin.has_value();
    EXPECT_EQ(c.haze + c.unseen, p.size() - count(v, 0, p.size(), SurfaceVerdict::kKept));
  }
  // Off: every point kept.
  SurfaceOptions off;
  off.enabled = false;
  EXPECT_EQ(count(judgeSurfaces(p, o, off), 0, p.size(), SurfaceVerdict::kKept), p.size());
}

TEST(Surfaces, ALevelLayerAboveTheSensorIsNoTopItSawAThinTableBelowItIs) {
  std::mt19937_64 rng(4);
  const std::vector<Patch> scene = {{0.3, 3.0, -1.0, 1.0, 0.0},    // the floor
                                    {1.2, 1.8, -0.3, 0.3, 0.70}};  // a table top 0.7 m up
  // Seen from 1.0 m up: the table from above, and stays.
  std::vector<Point3f> p = scan({0.0, 0.0, 1.0}, scene, 0.25, rng);
  std::size_t on_table = 0;
  for (const Point3f& q : p) on_table += std::fabs(q.z - 0.7) < 0.02 ? 1 : 0;
  ASSERT_GT(on_table, 200u);
  const std::size_t seen = p.size();
  // A dense level layer at 1.2 m, above the sensor (what only its underside could show).
  for (double x = 1.0; x <= 1.3; x += 0.005)
    for (double y = -0.1; y <= 0.1; y += 0.005)
      p.push_back({static_cast<float>(x), static_cast<float>(y), 1.2f});
  SurfaceCounts c;
  const std::vector<SurfaceVerdict> v = judgeSurfaces(p, Vec3{0.0, 0.0, 1.0}, {}, &c);
  EXPECT_GE(count(v, 0, seen, SurfaceVerdict::kKept), seen - seen / 500);
  std::size_t table_kept = 0;
  for (std::size_t i = 0; i < seen; ++i)
    table_kept += std::fabs(p[i].z - 0.7) < 0.02 && v[i] == SurfaceVerdict::kKept ? 1 : 0;
  // (Returns of the table's front row that form no dense band of their own, in a column whose
  // floor is seen beneath it, go: its front edge may come up to a column late.)
  EXPECT_GE(table_kept, on_table - on_table / 10);
  if (std::getenv("FOOTHOLDS_VERBOSE"))
    for (std::size_t i = 0; i < seen; ++i)
      if (v[i] != SurfaceVerdict::kKept)
        std::printf("dropped %d: %.3f %.3f %.3f\n", static_cast<int>(v[i]), p[i].x, p[i].y, p[i].z);
  EXPECT_EQ(count(v, seen, p.size(), SurfaceVerdict::kKept), 0u);
  EXPECT_GT(count(v, seen, p.size(), SurfaceVerdict::kUnseen), 0u);
  EXPECT_FALSE(c.origin_rejected);
  // Without the origin the facing rule cannot apply: the layer stays.
  const std::vector<SurfaceVerdict> w = judgeSurfaces(p, std::nullopt, {});
  EXPECT_EQ(count(w, seen, p.size(), SurfaceVerdict::kKept), p.size() - seen);
}

TEST(Surfaces, ACloudOfManyTopsAboveItsOriginIsNoScanFromIt) {
  // Stairs climbing above the origin given (a fused map, seen from above by later poses): the
  // origin's rules are not applied, and nothing of the stairs is dropped.
  std::mt19937_64 rng(5);
  std::vector<Patch> stairs;
  for (int k = 0; k < 6; ++k) stairs.push_back({1.0 + 0.3 * k, 1.3 + 0.3 * k, -0.4, 0.4, 0.2 * k});
  const std::vector<Point3f> p = scan({0.0, 0.0, 3.0}, stairs, 0.25, rng);
  SurfaceCounts c;
  const std::vector<SurfaceVerdict> v = judgeSurfaces(p, Vec3{0.0, 0.0, 0.5}, {}, &c);
  EXPECT_TRUE(c.origin_rejected);
  EXPECT_GT(c.rejected_share, 0.3);
  EXPECT_GE(count(v, 0, p.size(), SurfaceVerdict::kKept), p.size() - p.size() / 500);
  // Allowed any share, the rule holds: the tops above that origin are unseen.
  SurfaceOptions strict;
  strict.max_unseen_share = 1.0;
  const std::vector<SurfaceVerdict> w = judgeSurfaces(p, Vec3{0.0, 0.0, 0.5}, strict, &c);
  EXPECT_FALSE(c.origin_rejected);
  EXPECT_GT(p.size() - count(w, 0, p.size(), SurfaceVerdict::kKept), p.size() / 4);
  EXPECT_GT(count(w, 0, p.size(), SurfaceVerdict::kUnseen), p.size() / 4);
}

TEST(Surfaces, FarAndHugeCoordinatesAreKeptNotMisjudged) {
  std::vector<Point3f> p = {{1e30f, 0.f, 0.f}, {0.f, -1e30f, 1.f}, {3e8f, 3e8f, 0.5f}};
  const std::vector<SurfaceVerdict> v = judgeSurfaces(p, Vec3{0, 0, 1}, {});
  EXPECT_EQ(count(v, 0, p.size(), SurfaceVerdict::kKept), p.size());
}

TEST(Surfaces, OptionsAreValidatedByName) {
  SurfaceOptions o;
  o.column = 0.0;
  try {
    o.validate();
    ADD_FAILURE() << "a zero column validated";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("perception.surface_column"), std::string::npos);
  }
}

}  // namespace
}  // namespace footholds::perception
