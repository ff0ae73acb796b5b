// The classic results (CAPTURE_MATH.md): flat ground and paper eq. (11), reproduced by the
// exact solver to 1e-9 m and by the shooting method within its tolerance.
#include "capture/lip.h"

#include <gtest/gtest.h>

#include "capture/enumerate.h"
#include "capture/exact.h"
#include "capture/shooting.h"

namespace footholds::capture {
namespace {

constexpr double g = kDefaultGravity;

struct LipCase {
  double z0, vx, k, zb;
};

class LipClosedForm : public ::testing::TestWithParam<LipCase> {};

TEST_P(LipClosedForm, ExactSolverMatchesEq11) {
  const LipCase c = GetParam();
  const State s{0.3, c.z0, c.vx, c.k * c.vx};
  const std::optional<double> xi = lipCapturePointSloped(s, c.zb, g);
  ASSERT_TRUE(xi.has_value());
  // A long flat segment at height zb on both sides of the CoM.
  const TerrainIndex terrain(Terrain{{{-20.0, c.zb}, {20.0, c.zb}}});
  const auto cp = firstCapturePoint(terrain, s, 0.0, CaptureOptions{});
  ASSERT_TRUE(cp.has_value());
  EXPECT_NEAR(cp->point.x, *xi, 1e-9);
  EXPECT_EQ(cp->point.z, c.zb);
  // The straight path is the parabola with a = 0: Algorithm 2 at xi returns a = 0.
  const auto cap = exactCurvature(s, {*xi, c.zb}, g);
  ASSERT_TRUE(cap.has_value());
  EXPECT_NEAR(cap->a, 0.0, 1e-9);
  if (c.k == 0.0) {
    EXPECT_NEAR(cp->point.x, *lipCapturePointFlat(s, c.zb, g), 1e-9);
  }
}

TEST_P(LipClosedForm, ShootingMatchesEq11WithinTolerance) {
  const LipCase c = GetParam();
  const State s{0.3, c.z0, c.vx, c.k * c.vx};
  const double xi = *lipCapturePointSloped(s, c.zb, g);
  const ParabolaPath line = ParabolaPath::fromState(s, 0.0);
  ShootingOptions opt;
  const double far = s.x + 3.0 * (xi - s.x);
  const ShootingResult r = shootingCapturePoint(line, s, {s.x - 1.0, c.zb}, {far, c.zb}, g, opt);
  ASSERT_TRUE(r.found);
  // Bisection stops once the CoM gets within (dp, dv) of rest over the base; the base is
  // then within a few dp of the true capture point.
  EXPECT_NEAR(r.value, xi, 5.0 * opt.position_tolerance);
  EXPECT_GT(r.iterations, 1);
}

TEST_P(LipClosedForm, MirroredForNegativeVelocity) {
  // Moving towards -x: the mirror image (x -> 2 x0 - x, vx -> -vx, vz kept) of the forward
  // problem, whose capture point eq. (11) gives.
  const LipCase c = GetParam();
  const State fwd{0.3, c.z0, c.vx, c.k * c.vx};
  const State back{0.3, c.z0, -c.vx, c.k * c.vx};
  const TerrainIndex terrain(Terrain{{{-20.0, c.zb}, {20.0, c.zb}}});
  const auto cp = firstCapturePoint(terrain, back, 0.0, CaptureOptions{});
  ASSERT_TRUE(cp.has_value());
  const double xi_fwd = *lipCapturePointSloped(fwd, c.zb, g);
  EXPECT_NEAR(cp->point.x, 2.0 * fwd.x - xi_fwd, 1e-9);
  EXPECT_LT(cp->point.x, back.x);
  // Eq. (11) carries the sign of vx0 itself.
  EXPECT_NEAR(cp->point.x, *lipCapturePointSloped(back, c.zb, g), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(
    SlopesAndHeights, LipClosedForm,
    ::testing::Values(LipCase{1.0, 1.0, 0.0, 0.0}, LipCase{0.8, 0.5, 0.0, 0.2},
                      LipCase{1.2, 2.0, 0.0, -0.3}, LipCase{1.0, 1.0, 0.2, 0.0},
                      LipCase{1.0, 1.0, -0.2, 0.0}, LipCase{0.9, 1.5, 0.4, 0.1},
                      LipCase{0.9, 1.5, -0.4, -0.2}, LipCase{1.1, 0.7, 0.1, 0.3},
                      LipCase{1.0, 2.5, -0.1, 0.4}, LipCase{0.8, 1.0, -0.5, -0.5}));

}  // namespace
}  // namespace footholds::capture
