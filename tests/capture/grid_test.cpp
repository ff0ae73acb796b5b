// The candidate grid (INTERFACES.md, "Candidate grid"): which grid points each segment holds,
// against exact integer arithmetic on decimal coordinates, and the regressions of the Fig. 9
// problem (datasets/capture/fig9_uneven.json), where 0.36 / 0.01 rounds to 36.00000000000001.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include "capture/enumerate.h"

namespace footholds::capture {
namespace {

/// datasets/capture/fig9_uneven.json: the state and terrain (the test links the core alone).
const State kFig9State{1.0, 0.8, 1.0, -0.4};
const Terrain kFig9Terrain{{{0.6, 0.0}, {1.16, 0.0}, {1.16, 0.08}, {1.27, 0.08}, {1.33, 0.02}},
                           {{1.36, -0.06}, {1.52, -0.06}, {1.52, 0.04}, {1.70, 0.10}}};

TEST(Grid, Fig9KeepsTheCandidateAtTheStartOfPolylineOne) {
  CaptureOptions opt;  // resolution 0.01, exact, no limits
  std::vector<Candidate> out;
  enumerateCandidates(TerrainIndex(kFig9Terrain), kFig9State, opt, out);
  std::map<long, std::vector<std::pair<int, int>>> by_k;
  for (const Candidate& c : out) by_k[c.k].push_back({c.polyline, c.segment});
  // x = 1.36 (k = 36) starts polyline 1: its candidate is there, once.
  ASSERT_EQ(by_k[36].size(), 1u);
  EXPECT_EQ(by_k[36][0], std::make_pair(1, 0));
  // x = 1.16 (k = 16) is the riser of polyline 0: once, on the segment before it.
  ASSERT_EQ(by_k[16].size(), 1u);
  EXPECT_EQ(by_k[16][0], std::make_pair(0, 0));
  // Candidates exist only where a capture path does (up to k = 37 here); the grid itself holds
  // every point over the terrain once, 0.61 .. 1.70, but for the gap 1.34, 1.35 between the
  // polylines; the riser of polyline 1 (x = 1.52, k = 52) on its segment 0.
  std::map<long, std::vector<std::pair<int, int>>> grid;
  const TerrainIndex index(kFig9Terrain);
  for (const TerrainSegment& seg : index.segments()) {
    if (seg.vertical) continue;
    const GridRange r = gridRange(kFig9State.x, 1.0, opt.resolution, seg);
    for (long k = r.first; k <= r.last; ++k) grid[k].push_back({seg.polyline, seg.segment});
  }
  for (long k = 1; k <= 70; ++k)
    EXPECT_EQ(grid.count(k), (k == 34 || k == 35) ? 0u : 1u) << "k = " << k;
  EXPECT_EQ(grid.size(), 68u);
  ASSERT_EQ(grid[52].size(), 1u);
  EXPECT_EQ(grid[52][0], std::make_pair(1, 0));
  // Every candidate stands on the grid point and segment the grid gives.
  for (const Candidate& c : out) {
    ASSERT_EQ(grid[c.k].size(), 1u) << "k = " << c.k;
    EXPECT_EQ(grid[c.k][0], std::make_pair(c.polyline, c.segment)) << "k = " << c.k;
  }
}

/// Floor and ceiling division of integers (any signs).
std::int64_t floorDiv(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}
std::int64_t ceilDiv(std::int64_t a, std::int64_t b) { return -floorDiv(-a, b); }

TEST(Grid, MembershipMatchesExactArithmeticOnDecimalTerrains) {
  // Coordinates with 4 decimals, as integers X (metres = X / 1e4): the reference decides
  // membership exactly; the grid works on the doubles nearest to X / 1e4.
  constexpr double kScale = 1e4;
  std::mt19937_64 rng(20261215);
  const std::int64_t steps[] = {100, 50, 200, 1000, 2500, 1};  // 0.01, 0.005, ..., 0.0001 m
  long checked = 0, on_grid = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const std::int64_t R = steps[rng() % 6];
    const int sigma = (rng() % 2) ? 1 : -1;
    // CoM anywhere up to 1e5 m (far positions make the rounding of x - x0 larger).
    const std::int64_t X0 = static_cast<std::int64_t>(rng() % 2000001) - 1000000 +
                            ((trial % 5 == 0) ? static_cast<std::int64_t>(rng() % 1000000000) : 0);
    Polyline line;
    std::vector<std::int64_t> X;
    std::int64_t x = X0 - 5 * R + static_cast<std::int64_t>(rng() % 50);
    const int n = 2 + static_cast<int>(rng() % 12);
    for (int v = 0; v < n; ++v) {
      const int kind = static_cast<int>(rng() % 4);
      if (v > 0 && kind == 0) {
        // a vertical riser: same x
      } else if (kind == 1) {
        // the next grid point ahead of the current x (exactly on the grid, in decimal)
        const std::int64_t k =
            floorDiv(sigma * (x - X0), R) + 1 + static_cast<std::int64_t>(rng() % 4);
        x = X0 + sigma * k * R;
        if (sigma < 0) x = X0 + sigma * k * R;
      } else {
        x += static_cast<std::int64_t>(rng() % (4 * static_cast<std::uint64_t>(R))) + 1;
      }
      X.push_back(x);
      line.push_back({static_cast<double>(x) / kScale, 0.001 * static_cast<double>(rng() % 100)});
    }
    const TerrainIndex index(Terrain{line});
    const double x0 = static_cast<double>(X0) / kScale, res = static_cast<double>(R) / kScale;
    for (const TerrainSegment& seg : index.segments()) {
      if (seg.vertical) continue;
      const auto v = static_cast<std::size_t>(seg.segment);
      const std::int64_t D1 = sigma * (X[v] - X0), D2 = sigma * (X[v + 1] - X0);
      std::int64_t first = std::max<std::int64_t>(1, ceilDiv(std::min(D1, D2), R));
      std::int64_t last = floorDiv(std::max(D1, D2), R);
      // Owned by an earlier non-vertical segment (across risers)?
      std::size_t j = v;
      while (j > 0 && X[j - 1] == X[j]) --j;
      if (j > 0 && D1 % R == 0) {
        ++on_grid;
        if (first == D1 / R) ++first;
        if (last == D1 / R) --last;
      }
      const GridRange got = gridRange(x0, sigma, res, seg);
      const bool want_empty = first > last;
      ASSERT_EQ(got.empty(), want_empty)
          << "trial " << trial << " segment " << v << ": X " << X[v] << " .. " << X[v + 1]
          << ", X0 " << X0 << ", R " << R << ", sigma " << sigma;
      if (!want_empty) {
        ASSERT_EQ(got.first, first) << "trial " << trial << " segment " << v;
        ASSERT_EQ(got.last, last) << "trial " << trial << " segment " << v;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000);
  EXPECT_GT(on_grid, 1000);  // many segments start exactly on a grid point
}

TEST(TerrainIndexBound, MaxHeightBoundsEveryOverlappingSegmentAndNoMore) {
  // Against brute force on random terrains, sorted or not (polylines in any order, overhangs).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int trial = 0; trial < 300; ++trial) {
    Terrain t;
    const int lines = 1 + static_cast<int>(rng() % 5);
    for (int l = 0; l < lines; ++l) {
      Polyline p;
      double x = u(rng);
      const int n = 2 + static_cast<int>(rng() % 40);
      for (int v = 0; v < n; ++v) {
        p.push_back({x, u(rng)});
        x += (rng() % 7 == 0) ? 0.0 : std::fabs(u(rng)) * 0.2;
      }
      t.push_back(p);
    }
    const TerrainIndex index(t);
    for (int q = 0; q < 50; ++q) {
      double lo = u(rng) * 2.0, hi = u(rng) * 2.0;
      if (lo > hi) std::swap(lo, hi);
      double overlapping = -INFINITY, considered = -INFINITY;
      for (const TerrainSegment& s : index.segments()) {
        if (s.x_hi >= lo && s.x_lo <= hi) overlapping = std::max(overlapping, s.z_hi);
        if (s.x_lo <= hi) considered = std::max(considered, s.z_hi);
      }
      const double b = index.maxHeightBound(lo, hi);
      EXPECT_GE(b, overlapping) << "trial " << trial;
      EXPECT_LE(b, considered) << "trial " << trial;
    }
  }
}

}  // namespace
}  // namespace footholds::capture
