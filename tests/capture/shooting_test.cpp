#include "capture/shooting.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "capture/exact.h"

namespace footholds::capture {
namespace {

constexpr double g = kDefaultGravity;

TEST(Shoot, ClassifiesOvershootUndershootAndCapture) {
  // Flat ground, horizontal path: the LIP capture point is sqrt(z0 / g) vx0 ahead.
  const ParabolaPath flat(0.0, 0.0, 0.0, 1.0);
  const double xi = std::sqrt(1.0 / g);
  ShootingOptions opt;
  EXPECT_EQ(shoot(flat, 0.0, 1.0, {0.9 * xi, 0.0}, g, opt).outcome, ShotOutcome::kOvershoot);
  EXPECT_EQ(shoot(flat, 0.0, 1.0, {1.1 * xi, 0.0}, g, opt).outcome, ShotOutcome::kUndershoot);
  const Shot c = shoot(flat, 0.0, 1.0, {xi, 0.0}, g, opt);
  EXPECT_EQ(c.outcome, ShotOutcome::kCaptured);
  EXPECT_LT(std::fabs(c.x - xi), opt.position_tolerance);
  EXPECT_LT(std::fabs(c.xd), opt.velocity_tolerance);
  // A base above the path's tangent line: the rod starts tangent-or-worse.
  EXPECT_EQ(shoot(flat, 0.0, 1.0, {0.3, 1.5}, g, opt).outcome, ShotOutcome::kTangency);
}

TEST(Shoot, StopsAtTheHorizon) {
  const ParabolaPath flat(0.0, 0.0, 0.0, 1.0);
  ShootingOptions opt;
  opt.horizon = 0.01;
  const Shot s = shoot(flat, 0.0, 1.0, {std::sqrt(1.0 / g), 0.0}, g, opt);
  EXPECT_EQ(s.outcome, ShotOutcome::kHorizon);
  EXPECT_NEAR(s.t, 0.01, 1e-12);
}

TEST(ShootingCurvature, AgreesWithTheClosedFormAndReportsIterations) {
  const State s{1.0, 0.8, 1.0, -0.4};  // paper Fig. 9
  ShootingOptions opt;
  for (double xb : {1.18, 1.22, 1.26, 1.3}) {
    const Point2 base{xb, 0.0};
    const auto exact = exactCurvature(s, base, g);
    ASSERT_TRUE(exact);
    const ShootingResult r = shootingCurvature(s, base, g, opt);
    ASSERT_TRUE(r.found) << xb;
    EXPECT_GT(r.iterations, 2);
    EXPECT_LE(r.iterations, opt.max_iterations);
    // Compare as CoM heights at rest over the base (a D^2 scale).
    const double D = xb - s.x;
    EXPECT_NEAR(r.value * D * D, exact->a * D * D, 2e-3) << xb;
  }
}

TEST(ShootingCurvature, NotFoundWhenEvenTheHighestPathOvershoots) {
  // The paper's Algorithm 2: starting at a_max, an overshoot means no capture in range.
  const State s{0.0, 1.0, 3.0, 0.0};
  ShootingOptions opt;
  const ShootingResult r =
      shootingCurvature(s, {0.05, 0.0}, g, opt, Range{0.5, 1.2});  // much too close
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.iterations, 1);
}

TEST(ShootingCapturePoint, FindsTheCapturePointOfACurvedPath) {
  const State s{0.0, 0.9, 1.2, 0.1};
  const double a = 1.5;
  const ForwardFrame f = ForwardFrame::of(s, g);
  const SegmentCaptures exact = exactCapturesOnSegment(f, a, {0.0, 0.05}, {1.0, 0.05});
  ASSERT_EQ(exact.count, 1);
  const ParabolaPath path = ParabolaPath::fromState(s, a);
  ShootingOptions opt;
  const ShootingResult r = shootingCapturePoint(path, s, {0.0, 0.05}, {1.0, 0.05}, g, opt);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.value, exact.d[0], 5.0 * opt.position_tolerance);
  EXPECT_DOUBLE_EQ(r.z, 0.05);
}

TEST(ShootingCapturePoint, MirrorsNegativeVelocity) {
  const State fwd{0.5, 0.9, 1.2, 0.1};
  const State back{0.5, 0.9, -1.2, 0.1};
  const ParabolaPath pf = ParabolaPath::fromState(fwd, 0.8);
  const ParabolaPath pb = ParabolaPath::fromState(back, 0.8);
  ShootingOptions opt;
  const ShootingResult rf = shootingCapturePoint(pf, fwd, {0.5, 0.0}, {2.0, 0.0}, g, opt);
  const ShootingResult rb = shootingCapturePoint(pb, back, {-1.0, 0.0}, {0.5, 0.0}, g, opt);
  ASSERT_TRUE(rf.found);
  ASSERT_TRUE(rb.found);
  EXPECT_NEAR(rb.value, 2.0 * 0.5 - rf.value, 1e-9);
  EXPECT_EQ(rf.iterations, rb.iterations);
}

TEST(ShootingOptions, ValidationNamesTheField) {
  ShootingOptions o;
  o.dt = -1.0;
  try {
    o.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(std::string(e.what()).find("shooting.dt"), std::string::npos) << e.what();
  }
  o = ShootingOptions{};
  o.max_iterations = 0;
  EXPECT_THROW(o.validate(), Error);
  o = ShootingOptions{};
  o.horizon = 1e6;
  o.dt = 1e-6;
  EXPECT_THROW(o.validate(), Error);  // 1e12 steps per shot
}

}  // namespace
}  // namespace footholds::capture
