// The capture atlas (pipeline/atlas.h) on synthetic height fields sampled as dense clouds:
// flat ground against the closed form of the capture distance, a mirrored and a quarter-turned
// scene against the original, every push against `footholds run`'s pipeline with that
// velocity, and the query API.
#include "pipeline/atlas.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "pipeline/run.h"

namespace footholds::pipeline {
namespace {

constexpr double kG = 9.81;
constexpr double kH = 1.0;  // CoM height above the ground

/// Points on a grid of cell centres ((i + 0.5) h, (j + 0.5) h) within `radius` of the origin
/// (a mirror or a quarter turn maps the grid onto itself), on the height field z(x, y).
perception::LoadedInput gridCloud(
    const std::function<double(double, double)>& z, double radius = 2.5, double h = 0.02,
    const std::function<std::pair<double, double>(double, double)>& place = nullptr) {
  std::vector<perception::Point3f> pts;
  const int n = static_cast<int>(radius / h);
  for (int i = -n; i < n; ++i)
    for (int j = -n; j < n; ++j) {
      const double x = (i + 0.5) * h, y = (j + 0.5) * h;
      if (x * x + y * y > radius * radius) continue;
      auto [wx, wy] = place ? place(x, y) : std::make_pair(x, y);
      pts.push_back({static_cast<float>(wx), static_cast<float>(wy), static_cast<float>(z(x, y))});
    }
  perception::LoadedInput in;
  in.format = "pcd";
  in.points = pts.size();
  in.cloud = perception::PointCloud(pts);
  return in;
}

/// A scene with structure that no symmetry of the grid keeps: a 0.15 m block off the axes,
/// a ditch and a ramp.
double structured(double x, double y) {
  if (x > 0.61 && y > -0.31 && x < 1.79) return 0.15;
  if (y > 0.81 && y < 1.13) return -0.2;
  if (x < -0.5) return 0.1 * (-0.5 - x);
  return 0.0;
}

AtlasRequest request(int directions, std::vector<double> speeds, Config config = {}) {
  AtlasRequest r;
  r.com = {0.0, 0.0, kH};
  r.directions = evenDirections(directions);
  r.speeds = std::move(speeds);
  r.config = std::move(config);
  r.config.perception.filter.crop_radius = 2.2;
  // Cells of 2.5 cm around the CoM's: no foothold of the 1 cm grid along an axis lies on a
  // cell boundary (0.01 k = 0.0125 (2 j + 1) has no solution), so that mirrors and quarter
  // turns map footholds to the mirrored and turned cells.
  r.config.atlas.raster_resolution = 0.025;
  return r;
}

/// Only the com_height limit, as the closed form assumes.
Config comHeightOnly(double lo, double hi) {
  Config c;
  c.capture.limits = capture::Limits{};
  c.capture.limits.com_height = capture::Range{lo, hi};
  return c;
}

TEST(Atlas, FlatGroundMatchesTheClosedFormOfEveryPush) {
  // LIP on flat ground, CoM H above it: a foothold at distance D captures the push v with
  // com_height gamma when D^2 = 2 v^2 H^2 / (g (gamma + H)); the window [lo, hi] of gamma
  // makes the feasible set the distances [D(hi), D(lo)] along the push.
  const double lo = 0.8, hi = 1.1;
  const AtlasRequest req = request(12, {0.4, 0.7, 1.0, 1.3}, comHeightOnly(lo, hi));
  const Atlas a = buildAtlas(gridCloud([](double, double) { return 0.0; }), 0.0, req, false);
  ASSERT_EQ(a.pushes.size(), 48u);
  const double res = req.config.capture.resolution;
  auto dist = [&](double v, double gamma) {
    return std::sqrt(2.0 * v * v * kH * kH / (kG * (gamma + kH)));
  };
  for (const AtlasPush& p : a.pushes) {
    const double v = a.speeds[static_cast<std::size_t>(p.speed)];
    const double d_near = dist(v, hi), d_far = dist(v, lo);
    int feasible = 0;
    for (const capture::Candidate& c : p.candidates) {
      EXPECT_NEAR(c.z, 0.0, 1e-12);
      if (std::fabs(c.x - d_near) < 1e-9 || std::fabs(c.x - d_far) < 1e-9) continue;
      const bool inside = c.x > d_near && c.x < d_far;
      EXPECT_EQ(c.feasible(), inside) << "v " << v << " x " << c.x;
      feasible += c.feasible() ? 1 : 0;
    }
    // Every grid point of the interval is a candidate.
    const long expected = static_cast<long>(std::floor(d_far / res - 1e-9)) -
                          static_cast<long>(std::ceil(d_near / res + 1e-9)) + 1;
    EXPECT_EQ(feasible, expected) << "v " << v;
  }
  // The raster's max_speed: for each cell, the fastest speed whose interval holds a grid
  // point of some direction inside the cell, from the closed form alone.
  const AtlasRaster& r = a.raster;
  std::vector<float> expect(r.max_speed.size(), std::nanf(""));
  struct Count {
    int directions = 0, last = -1;
  };
  std::vector<Count> dirs(r.max_speed.size());
  for (std::size_t i = 0; i < a.directions.size(); ++i) {
    const auto& d = a.directions[i].plane;
    for (long k = 1; k * res < 2.0; ++k) {
      const double s = static_cast<double>(k) * res;
      int col = 0, row = 0;
      if (!r.cellOf(s * d.dx(), s * d.dy(), &col, &row)) continue;
      const std::size_t cell = r.index(col, row);
      for (double v : a.speeds) {
        if (!(s > dist(v, hi) && s < dist(v, lo))) continue;
        expect[cell] = std::isnan(expect[cell]) ? static_cast<float>(v)
                                                : std::max(expect[cell], static_cast<float>(v));
        if (dirs[cell].last != static_cast<int>(i))
          ++dirs[cell].directions, dirs[cell].last = static_cast<int>(i);
      }
    }
  }
  int cells = 0;
  for (std::size_t i = 0; i < expect.size(); ++i) {
    ASSERT_EQ(std::isnan(expect[i]), std::isnan(r.max_speed[i])) << "cell " << i;
    if (std::isnan(expect[i])) continue;
    ++cells;
    EXPECT_EQ(expect[i], r.max_speed[i]);
    EXPECT_EQ(dirs[i].directions, r.directions[i]);
    EXPECT_NEAR(r.elevation[i], 0.0, 1e-6);
  }
  EXPECT_GT(cells, 50);
  // The disc: the fastest push's cells lie at its straight-path distance v sqrt(H / g) (the
  // capture point of gamma = H, inside the window) within the window's spread.
  const double vmax = a.speeds.back();
  for (int row = 0; row < r.height; ++row)
    for (int col = 0; col < r.width; ++col) {
      if (r.max_speed[r.index(col, row)] != static_cast<float>(vmax)) continue;
      const double cx = r.origin_x + (col + 0.5) * r.resolution;
      const double cy = r.origin_y + (row + 0.5) * r.resolution;
      const double rho = std::hypot(cx, cy);
      EXPECT_GT(rho, dist(vmax, hi) - r.resolution);
      EXPECT_LT(rho, dist(vmax, lo) + r.resolution);
      EXPECT_LT(std::fabs(rho - vmax * std::sqrt(kH / kG)), 0.1);
    }
}

/// Candidates equal within `tol` (0: bit for bit).
void expectSameCandidates(const std::vector<capture::Candidate>& a,
                          const std::vector<capture::Candidate>& b, double tol,
                          const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].x, b[i].x, tol) << what;
    EXPECT_NEAR(a[i].z, b[i].z, tol) << what;
    EXPECT_NEAR(a[i].a, b[i].a, tol + 1e-12 * std::fabs(b[i].a)) << what;
    EXPECT_NEAR(a[i].com_height, b[i].com_height, tol) << what;
    EXPECT_EQ(a[i].violations, b[i].violations) << what << " x " << a[i].x;
    if (tol == 0.0) {
      EXPECT_EQ(a[i].x, b[i].x) << what;
      EXPECT_EQ(a[i].a, b[i].a) << what;
      EXPECT_EQ(a[i].b, b[i].b) << what;
    }
  }
}

void expectSameTerrain(const capture::Terrain& a, const capture::Terrain& b, double tol,
                       const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].size(), b[i].size()) << what << " polyline " << i;
    for (std::size_t j = 0; j < a[i].size(); ++j) {
      EXPECT_NEAR(a[i][j].x, b[i][j].x, tol) << what;
      EXPECT_NEAR(a[i][j].z, b[i][j].z, tol) << what;
    }
  }
}

TEST(Atlas, MirroredSceneGivesTheMirroredAtlas) {
  const AtlasRequest req = request(8, {0.6, 1.0, 1.4});
  const Atlas a = buildAtlas(gridCloud(structured), 0.0, req, false);
  const Atlas m =
      buildAtlas(gridCloud([](double x, double y) { return structured(x, y); }, 2.5, 0.02,
                           [](double x, double y) { return std::make_pair(x, -y); }),
                 0.0, req, false);
  int feasible = 0;
  for (std::size_t i = 0; i < 8; ++i) {
    const std::size_t j = (8 - i) % 8;  // direction i mirrored: (dx, -dy)
    EXPECT_NEAR(a.directions[i].plane.dx(), m.directions[j].plane.dx(), 1e-15);
    EXPECT_NEAR(a.directions[i].plane.dy(), -m.directions[j].plane.dy(), 1e-15);
    const std::string what = "direction " + std::to_string(i);
    expectSameTerrain(a.directions[i].terrain, m.directions[j].terrain, 1e-6, what);
    for (std::size_t k = 0; k < a.speeds.size(); ++k) {
      expectSameCandidates(a.push(i, k).candidates, m.push(j, k).candidates, 1e-6, what);
      feasible += a.push(i, k).feasible;
    }
  }
  EXPECT_GT(feasible, 50);
  // The raster mirrors about the CoM's row, cell for cell.
  ASSERT_EQ(a.raster.width, m.raster.width);
  for (int row = 0; row < a.raster.height; ++row)
    for (int col = 0; col < a.raster.width; ++col) {
      const std::size_t p = a.raster.index(col, row);
      const std::size_t q = m.raster.index(col, a.raster.height - 1 - row);
      EXPECT_EQ(a.raster.directions[p], m.raster.directions[q]);
      if (!std::isnan(a.raster.max_speed[p]) || !std::isnan(m.raster.max_speed[q]))
        EXPECT_EQ(a.raster.max_speed[p], m.raster.max_speed[q]);
    }
}

TEST(Atlas, QuarterTurnedSceneGivesTheTurnedAtlas) {
  const AtlasRequest req = request(8, {0.6, 1.0, 1.4});
  const Atlas a = buildAtlas(gridCloud(structured), 0.0, req, false);
  const Atlas t = buildAtlas(
      gridCloud(structured, 2.5, 0.02, [](double x, double y) { return std::make_pair(-y, x); }),
      0.0, req, false);
  for (std::size_t i = 0; i < 8; ++i) {
    const std::size_t j = (i + 2) % 8;  // a quarter turn: two of the eight directions on
    EXPECT_EQ(-a.directions[i].plane.dy(), t.directions[j].plane.dx());
    EXPECT_EQ(a.directions[i].plane.dx(), t.directions[j].plane.dy());
    const std::string what = "direction " + std::to_string(i);
    expectSameTerrain(a.directions[i].terrain, t.directions[j].terrain, 1e-6, what);
    for (std::size_t k = 0; k < a.speeds.size(); ++k)
      expectSameCandidates(a.push(i, k).candidates, t.push(j, k).candidates, 1e-6, what);
  }
  // Cell (col, row) turns to (W - 1 - row, col).
  const int w = a.raster.width;
  ASSERT_EQ(w, a.raster.height);
  int cells = 0;
  for (int row = 0; row < w; ++row)
    for (int col = 0; col < w; ++col) {
      const std::size_t p = a.raster.index(col, row), q = t.raster.index(w - 1 - row, col);
      EXPECT_EQ(a.raster.directions[p], t.raster.directions[q]);
      cells += a.raster.directions[p] > 0 ? 1 : 0;
      if (!std::isnan(a.raster.min_speed[p]) || !std::isnan(t.raster.min_speed[q]))
        EXPECT_EQ(a.raster.min_speed[p], t.raster.min_speed[q]);
    }
  EXPECT_GT(cells, 20);
}

/// Each push of the atlas against runPipeline with that velocity and direction.
void expectEqualToRuns(const perception::LoadedInput& in, const AtlasRequest& req, const Atlas& a) {
  for (std::size_t i = 0; i < a.directions.size(); ++i)
    for (std::size_t k = 0; k < a.speeds.size(); ++k) {
      RunRequest rr;
      const auto d = req.directions[i];
      const double v = a.speeds[k];
      rr.com = req.com;
      rr.sensor_origin = req.sensor_origin;
      rr.vel = {v * d.first, v * d.second, req.vz};
      rr.direction = d;
      rr.config = req.config;
      rr.config.report.images = false;
      const RunResult r = runPipeline(in, 0.0, rr);
      const std::string what = "direction " + std::to_string(i) + " speed " + std::to_string(v);
      expectSameTerrain(r.problem.terrain, a.directions[i].terrain, 0.0, what);
      EXPECT_EQ(r.problem.vertex_uncertainty, a.directions[i].vertex_uncertainty) << what;
      expectSameCandidates(r.capture.candidates, a.push(i, k).candidates, 0.0, what);
    }
}

TEST(Atlas, EveryPushIsTheRunOfThatVelocity) {
  // Without the statistical outlier filter (whose threshold PCL takes from the whole
  // filtered cloud, the atlas's corridors or the run's one) every push is bit for bit the run.
  Config c;
  c.perception.filter.outlier_neighbors = 0;
  const perception::LoadedInput in = gridCloud(structured);
  AtlasRequest req = request(8, {0.7, 1.2}, c);
  // The runs carve free space from the sensor; the atlas does not (no saved map): the same
  // occupied voxels.
  req.sensor_origin = perception::Vec3{0.3, -0.2, 1.6};
  const Atlas a = buildAtlas(in, 0.0, req, false);
  EXPECT_FALSE(a.perception.ray_casting);
  expectEqualToRuns(in, req, a);
  EXPECT_GT(a.feasibleCount(), 20);
}

TEST(Atlas, OneDirectionIsTheRunWithEveryFilter) {
  const perception::LoadedInput in = gridCloud(structured);
  for (const auto& d : {std::make_pair(1.0, 0.0), std::make_pair(0.6, 0.8)}) {
    AtlasRequest req = request(1, {0.7, 1.2});
    req.directions = {d};
    const Atlas a = buildAtlas(in, 0.0, req, false);
    expectEqualToRuns(in, req, a);
  }
}

TEST(Atlas, QueriesAreExactOnComputedDirectionsAndFlaggedBetween) {
  const perception::LoadedInput in = gridCloud(structured);
  const AtlasRequest req = request(8, {0.7, 1.2});
  const Atlas a = buildAtlas(in, 0.0, req, false);
  // A computed direction at a speed between the atlas's: exactly the run of that velocity.
  const double v = 0.95;
  const AtlasQuery q =
      a.feasibleFootholds(v * a.directions[1].plane.dx(), v * a.directions[1].plane.dy());
  EXPECT_TRUE(q.exact);
  RunRequest rr;
  rr.com = req.com;
  rr.vel = {v * a.directions[1].plane.dx(), v * a.directions[1].plane.dy(), 0.0};
  rr.direction = req.directions[1];
  rr.config.perception.filter.crop_radius = 2.2;
  rr.config.report.images = false;
  const RunResult r = runPipeline(in, 0.0, rr);
  std::vector<const capture::Candidate*> feasible;
  for (const capture::Candidate& c : r.capture.candidates)
    if (c.feasible()) feasible.push_back(&c);
  ASSERT_EQ(q.footholds.size(), feasible.size());
  ASSERT_GT(feasible.size(), 0u);
  for (std::size_t i = 0; i < feasible.size(); ++i) {
    const perception::Vec3 w = r.plane.toWorld(feasible[i]->x, feasible[i]->z);
    EXPECT_NEAR(q.footholds[i].world[0], w.x, 1e-12);
    EXPECT_NEAR(q.footholds[i].world[1], w.y, 1e-12);
    EXPECT_EQ(q.footholds[i].direction, 1);
  }
  // Halfway between directions 0 and 1: both neighbours, flagged approximate.
  const double t = 0.5 * std::atan2(a.directions[1].plane.dy(), a.directions[1].plane.dx());
  const AtlasQuery between = a.feasibleFootholds(std::cos(t), std::sin(t));
  EXPECT_FALSE(between.exact);
  EXPECT_NEAR(between.angle_offset, t, 1e-12);
  bool zero = false, one = false;
  for (const AtlasFoothold& f : between.footholds)
    zero |= f.direction == 0, one |= f.direction == 1;
  EXPECT_TRUE(zero && one);
  EXPECT_THROW((void)a.feasibleFootholds(0.0, 0.0), Error);
}

TEST(Atlas, RequestsAreCheckedAndSpeedsParsed) {
  EXPECT_EQ(parseSpeeds("0.5:1.5:0.25"), (std::vector<double>{0.5, 0.75, 1.0, 1.25, 1.5}));
  EXPECT_EQ(parseSpeeds("0.2:0.8:0.2").size(), 4u);  // 0.8 within rounding of the grid
  EXPECT_EQ(parseSpeeds("1.2"), (std::vector<double>{1.2}));
  for (const char* bad : {"", "1:2", "a:2:0.1", "1:2:0", "2:1:0.1", "0:1:0.5", "-1", "0.1:1e6:1",
                          "1:2:0.1:3", "nan", "0.001:2:0.001"})
    EXPECT_THROW(parseSpeeds(bad), Error) << bad;
  const auto dirs = evenDirections(8);
  EXPECT_EQ(dirs[0], std::make_pair(1.0, 0.0));
  EXPECT_EQ(dirs[2], std::make_pair(0.0, 1.0));  // a quarter turn exactly
  EXPECT_EQ(dirs[4], std::make_pair(-1.0, 0.0));
  EXPECT_NEAR(dirs[3].first, -std::sqrt(0.5), 1e-15);
  EXPECT_THROW(evenDirections(0), Error);
  EXPECT_EQ(parseDirectionList("1,0;0,2").back(), std::make_pair(0.0, 1.0));
  for (const char* bad : {"1,0;", "1", "0,0", "1,0,0", "x,1"})
    EXPECT_THROW(parseDirectionList(bad), Error) << bad;
  const perception::LoadedInput in = gridCloud([](double, double) { return 0.0; }, 1.0);
  AtlasRequest req = request(4, {1.0});
  req.directions.push_back(req.directions.front());
  EXPECT_THROW(buildAtlas(in, 0.0, req, false), Error);  // a repeated direction
  req = request(4, {});
  EXPECT_THROW(buildAtlas(in, 0.0, req, false), Error);
  req = request(4, {1.0});
  req.vz = std::nan("");
  EXPECT_THROW(buildAtlas(in, 0.0, req, false), Error);
  req = request(4, {1.0});
  req.config.atlas.raster_resolution = 0.0;
  EXPECT_THROW(buildAtlas(in, 0.0, req, false), Error);
}

TEST(Atlas, AnAtlasOfMoreCandidatesThanFitIsRefused) {
  // Each push at 0.1 mm finds thousands of candidates on flat ground: 36 directions x 20
  // speeds pass the 2e6 that an atlas holds.
  const perception::LoadedInput in = gridCloud([](double, double) { return 0.0; }, 1.0);
  Config c;
  c.capture.resolution = 1e-4;
  std::vector<double> speeds;
  for (int i = 1; i <= 20; ++i) speeds.push_back(0.1 * i);
  const AtlasRequest req = request(36, speeds, c);
  try {
    (void)buildAtlas(in, 0.0, req, false);
    FAIL() << "an atlas over the candidate cap must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(std::string(e.what()).find("the atlas would hold over 2000000 candidates (36 "
                                         "directions x 20 speeds)"),
              std::string::npos)
        << e.what();
  }
  // The JSON, streamed one push at a time, holds every push and candidate in order.
  const AtlasRequest small = request(4, {0.7, 1.2});
  const Atlas a = buildAtlas(in, 0.0, small, false);
  std::ostringstream streamed;
  writeAtlasJson(streamed, small, a);
  const nlohmann::json doc = nlohmann::json::parse(streamed.str());
  ASSERT_EQ(doc["pushes"].size(), a.pushes.size());
  for (std::size_t k = 0; k < a.pushes.size(); ++k) {
    const nlohmann::json& p = doc["pushes"][k];
    ASSERT_EQ(p["candidates"].size(), a.pushes[k].candidates.size()) << k;
    EXPECT_EQ(p["speed"].get<double>(), small.speeds[static_cast<std::size_t>(a.pushes[k].speed)]);
    for (std::size_t i = 0; i < a.pushes[k].candidates.size(); ++i)
      EXPECT_EQ(p["candidates"][i]["x"].get<double>(), a.pushes[k].candidates[i].x);
  }
}

}  // namespace
}  // namespace footholds::pipeline
