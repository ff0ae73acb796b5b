#include "terrain2d/simplify.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/error.h"

namespace footholds::terrain2d {
namespace {

using capture::Point2;
using capture::Polyline;

/// Exact distance from p to the polyline: the minimum over all its segments (independent of
/// the library's one-pass measure).
double distanceToPolyline(Point2 p, const Polyline& poly) {
  double best = 1e300;
  for (std::size_t i = 0; i + 1 < poly.size(); ++i) {
    const Point2 a = poly[i], b = poly[i + 1];
    const double ex = b.x - a.x, ez = b.z - a.z, l2 = ex * ex + ez * ez;
    const double t = l2 > 0 ? std::clamp(((p.x - a.x) * ex + (p.z - a.z) * ez) / l2, 0.0, 1.0) : 0;
    best = std::min(best, std::hypot(p.x - a.x - t * ex, p.z - a.z - t * ez));
  }
  return best;
}

/// A random profile run: noise, steps, ramps and sine bumps mixed.
std::vector<Point2> randomRun(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 50 + static_cast<int>(2000 * u(rng) * u(rng));
  const double spacing = 0.005 + 0.03 * u(rng);
  const double noise = 0.006 * u(rng);
  const double amp = 0.2 * u(rng), freq = 1.0 + 10.0 * u(rng), ramp = -0.5 + u(rng);
  std::normal_distribution<double> nz(0.0, noise + 1e-12);
  std::vector<Point2> run;
  double step = 0.0;
  for (int i = 0; i < n; ++i) {
    const double s = i * spacing;
    if (u(rng) < 0.02) step += -0.3 + 0.6 * u(rng);
    run.push_back({s, step + amp * std::sin(freq * s) + ramp * s + nz(rng)});
  }
  return run;
}

TEST(Simplify, EverySampleWithinToleranceOnRandomProfiles) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t samples = 0, vertices = 0;
  for (int trial = 0; trial < 400; ++trial) {
    HeightProfile p;
    const int runs = 1 + trial % 3;
    for (int r = 0; r < runs; ++r) p.runs.push_back(randomRun(rng));
    SimplifyOptions opt;
    opt.tolerance = 0.002 + 0.03 * u(rng);
    SimplifyStats st;
    const capture::Terrain t = simplifyProfile(p, opt, &st);
    ASSERT_EQ(t.size(), p.runs.size());
    EXPECT_LE(st.max_deviation, opt.tolerance);
    for (std::size_t r = 0; r < t.size(); ++r) {
      const auto& run = p.runs[r];
      // The run's end points are kept exactly.
      EXPECT_EQ(t[r].front().x, run.front().x);
      EXPECT_EQ(t[r].front().z, run.front().z);
      EXPECT_EQ(t[r].back().x, run.back().x);
      EXPECT_EQ(t[r].back().z, run.back().z);
      for (const Point2& q : run)
        ASSERT_LE(distanceToPolyline(q, t[r]), opt.tolerance * (1 + 1e-9) + 1e-12)
            << "trial " << trial;
      for (std::size_t i = 1; i < t[r].size(); ++i) EXPECT_GE(t[r][i].x, t[r][i - 1].x);
      samples += run.size();
      vertices += t[r].size();
    }
  }
  EXPECT_LT(vertices * 2, samples);  // it does simplify
}

TEST(Simplify, NoisyStaircaseKeepsOneSegmentPerTreadAndRiser) {
  // 2 m sampled every 1 cm: treads 0.30 m deep, risers 0.15 m, noise uniform +-3 mm.
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> noise(-0.003, 0.003);
  HeightProfile p{{{}}};
  for (int i = 0; i <= 200; ++i) {
    const double s = 0.01 * i;
    p.runs[0].push_back({s, 0.15 * std::floor(s / 0.3 + 1e-9) + noise(rng)});
  }
  SimplifyOptions opt;
  opt.tolerance = 0.01;
  SimplifyStats st;
  const capture::Terrain t = simplifyProfile(p, opt, &st);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_GE(p.runs[0].size(), 10 * t[0].size()) << t[0].size() << " vertices";
  int treads = 0, risers = 0, vertical = 0;
  for (std::size_t i = 0; i + 1 < t[0].size(); ++i) {
    const double dx = t[0][i + 1].x - t[0][i].x, dz = t[0][i + 1].z - t[0][i].z;
    if (std::fabs(dz) > 0.1) {
      ++risers;
      vertical += dx == 0.0;
    } else {
      ++treads;
      EXPECT_LT(std::fabs(dz), 0.02);
    }
  }
  EXPECT_EQ(treads, 7);  // 0-0.3, ..., 1.8-2.0
  EXPECT_EQ(risers, 6);
  EXPECT_EQ(vertical, 6);  // snapped: never a foothold
  EXPECT_EQ(st.risers_snapped, 6u);
  for (const Point2& q : p.runs[0]) EXPECT_LE(distanceToPolyline(q, t[0]), opt.tolerance);
}

TEST(Simplify, DegenerateRuns) {
  SimplifyOptions opt;
  SimplifyStats st;
  // One sample: no segment, dropped. Two: one segment. Empty: nothing.
  HeightProfile p{{{{0.0, 1.0}}, {{0.0, 0.0}, {0.5, 0.1}}, {}}};
  capture::Terrain t = simplifyProfile(p, opt, &st);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].size(), 2u);
  EXPECT_EQ(st.dropped_runs, 1u);
  // Duplicates removed; unsorted input sorted; one s with two heights keeps the highest.
  p = HeightProfile{
      {{{0.2, 0.0}, {0.0, 0.0}, {0.1, 0.0}, {0.1, 0.0}, {0.3, 0.0}, {0.3, 0.5}, {0.4, 0.5}}}};
  const auto clean = cleanRun(p.runs[0]);
  ASSERT_EQ(clean.size(), 5u);
  EXPECT_EQ(clean[0].x, 0.0);
  EXPECT_EQ(clean[3].x, 0.3);
  EXPECT_EQ(clean[3].z, 0.5);
  t = simplifyProfile(p, opt);
  ASSERT_EQ(t.size(), 1u);
  for (const Point2& q : clean) EXPECT_LE(distanceToPolyline(q, t[0]), opt.tolerance);
  // All samples at one point: a single sample after cleaning.
  p = HeightProfile{{{{1.0, 2.0}, {1.0, 2.0}, {1.0, 2.0}}}};
  EXPECT_TRUE(simplifyProfile(p, opt).empty());
}

TEST(Simplify, NanSamplesAreRejected) {
  HeightProfile p{{{{0.0, 0.0}, {0.1, 0.0}}, {{0.5, 0.0}, {0.6, NAN}, {0.7, 0.0}}}};
  try {
    simplifyProfile(p, SimplifyOptions{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_STREQ(e.what(), "profile run 1 sample 1 is not finite (NaN or Inf)");
  }
  SimplifyOptions bad;
  bad.tolerance = -0.01;
  EXPECT_THROW(simplifyProfile(HeightProfile{}, bad), Error);
}

TEST(Simplify, FlatAndStraightRunsBecomeOneSegment) {
  HeightProfile p{{{}}};
  for (int i = 0; i <= 1000; ++i) p.runs[0].push_back({0.002 * i, 0.3 + 0.1 * 0.002 * i});
  const capture::Terrain t = simplifyProfile(p, SimplifyOptions{});
  ASSERT_EQ(t[0].size(), 2u);
}

}  // namespace
}  // namespace footholds::terrain2d

namespace footholds::terrain2d {
namespace {

TEST(Simplify, InferredSpansReachTheTerrainsVertices) {
  // A run bent at 0.4 (its vertices 0, 0.4, 1), a span around the bend and one beyond it.
  HeightProfile p;
  p.runs = {{{0.0, 0.0}, {0.2, 0.05}, {0.4, 0.1}, {0.7, 0.05}, {1.0, 0.0}}};
  p.inferred = {{{0.2, 0.6, 0.02}, {0.75, 0.8, 0.03}}};
  SimplifyOptions opt;
  capture::VertexUncertainty unc;
  InferredTerrain inf;
  const capture::Terrain t = simplifyProfile(p, opt, nullptr, &unc, &inf);
  ASSERT_EQ(t.size(), 1u);
  ASSERT_EQ(t[0].size(), 3u);
  EXPECT_DOUBLE_EQ(t[0][1].x, 0.4);
  // Position: only the vertex strictly inside a span (the bend) may be off, by its height.
  EXPECT_EQ(unc[0][0], 0.0);
  EXPECT_DOUBLE_EQ(unc[0][1], 0.02);
  EXPECT_EQ(unc[0][2], 0.0);
  // Height: each vertex the largest span its segments overlap.
  ASSERT_EQ(inf.height_uncertainty.size(), 1u);
  EXPECT_DOUBLE_EQ(inf.height_uncertainty[0][0], 0.02);
  EXPECT_DOUBLE_EQ(inf.height_uncertainty[0][1], 0.03);
  EXPECT_DOUBLE_EQ(inf.height_uncertainty[0][2], 0.03);
  ASSERT_TRUE(inf.any());
  EXPECT_TRUE(inf.covers(0, 0.3));
  EXPECT_FALSE(inf.covers(0, 0.65));
  EXPECT_FALSE(inf.covers(1, 0.3));
  // Without spans nothing changes.
  HeightProfile plain = p;
  plain.inferred.clear();
  capture::VertexUncertainty u2;
  InferredTerrain none;
  simplifyProfile(plain, opt, nullptr, &u2, &none);
  EXPECT_EQ(u2[0][1], 0.0);
  EXPECT_FALSE(none.any());
  // A bad span is an input error naming the run.
  HeightProfile bad = p;
  bad.inferred[0][0].height = -0.01;
  try {
    simplifyProfile(bad, opt);
    FAIL() << "accepted a span of negative height";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("run 0"), std::string::npos) << e.what();
  }
  bad.inferred = {{}, {}};
  EXPECT_THROW(simplifyProfile(bad, opt), Error);  // not one list per run
}

}  // namespace
}  // namespace footholds::terrain2d
