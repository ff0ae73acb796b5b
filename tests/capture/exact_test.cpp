#include "capture/exact.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "capture/path.h"
#include "capture/shooting.h"

namespace footholds::capture {
namespace {

constexpr double g = kDefaultGravity;

TEST(ExactCurvature, MakesTheOrbitalEnergyZeroAtTouchdown) {
  const State s{1.0, 0.8, 1.0, -0.4};  // paper Fig. 9
  for (double xb : {1.05, 1.1, 1.2, 1.25, 1.3}) {
    for (double zb : {-0.2, 0.0, 0.1}) {
      const auto cap = exactCurvature(s, {xb, zb}, g);
      if (!cap) continue;
      const double D = xb - s.x;
      // Base-centred: X0 = -D, Xd0 = vx0.
      const double E = parabolaOrbitalEnergy(cap->a, cap->gamma, -D, s.vx, g);
      EXPECT_NEAR(E, 0.0, 1e-13) << xb << " " << zb;
      // gamma is the path height above the base at rest.
      const ParabolaPath path = ParabolaPath::fromState(s, cap->a);
      EXPECT_NEAR(path.z(xb) - zb, cap->gamma, 1e-12);
      EXPECT_NEAR(cap->H, s.z + (s.vz / s.vx) * D - zb, 1e-15);
    }
  }
}

TEST(ExactCurvature, ValidityConditions) {
  const State s{0.0, 1.0, 1.0, 0.0};
  EXPECT_FALSE(exactCurvature(s, {0.0, 0.0}, g));   // D = 0
  EXPECT_FALSE(exactCurvature(s, {-0.3, 0.0}, g));  // behind the CoM
  EXPECT_FALSE(exactCurvature(s, {0.3, 1.2}, g));   // H <= 0: base above the tangent line
  // gamma > 0 <=> 2 vx^2 H > g D^2: at D = sqrt(2 vx^2 H / g) the CoM would end at the base.
  const double d_lim = std::sqrt(2.0 * 1.0 * 1.0 / g);
  EXPECT_TRUE(exactCurvature(s, {0.999 * d_lim, 0.0}, g));
  EXPECT_FALSE(exactCurvature(s, {1.001 * d_lim, 0.0}, g));
  EXPECT_FALSE(exactCurvature(State{0.0, 1.0, 0.0, 0.0}, {0.3, 0.0}, g));  // vx = 0
}

TEST(ExactCurvature, SpeedFromEnergyMatchesIntegration) {
  // Along the captured motion the speed known from E = 0 agrees with RK4 on eq. (3).
  const State s{0.0, 0.9, 1.3, 0.2};
  const Point2 base{0.4, 0.05};
  const auto cap = exactCurvature(s, base, g);
  ASSERT_TRUE(cap);
  const ParabolaPath path = ParabolaPath::fromState(s, cap->a);
  double x = 0.0, v = s.vx;
  const double dt = 1e-5;
  for (int i = 0; i < 40000; ++i) {
    const double k1 = horizontalAcceleration(path, x, v, base, g);
    const double k2 = horizontalAcceleration(path, x + 0.5 * dt * v, v + 0.5 * dt * k1, base, g);
    const double k3 = horizontalAcceleration(path, x + 0.5 * dt * (v + 0.5 * dt * k1),
                                             v + 0.5 * dt * k2, base, g);
    const double k4 =
        horizontalAcceleration(path, x + dt * (v + 0.5 * dt * k2), v + dt * k3, base, g);
    const double xn =
        x + dt / 6.0 * (v + 2 * (v + 0.5 * dt * k1) + 2 * (v + 0.5 * dt * k2) + (v + dt * k3));
    v += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    x = xn;
    if (i % 5000 == 0) {
      const double X = x - base.x;
      EXPECT_NEAR(v * v, capturedSpeedSquared(cap->a, cap->gamma, X, g), 1e-8);
      // The orbital energy is conserved along eq. (3).
      EXPECT_NEAR(parabolaOrbitalEnergy(cap->a, cap->gamma, X, v, g), 0.0, 1e-9);
    }
  }
}

TEST(ExactCapturesOnSegment, InvertsAlgorithm2) {
  // Algorithm 1 (given a, find D on a segment) and Algorithm 2 (given D, find a) agree.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 20000 && checked < 3000; ++trial) {
    const State s{0.0, 0.6 + 0.8 * u(rng), 0.3 + 2.5 * u(rng), -0.6 + 1.2 * u(rng)};
    const double d1 = 0.02 + 0.8 * u(rng);
    const double d2 = d1 + 0.02 + 0.6 * u(rng);
    const Point2 p1{d1, -0.3 + 0.6 * u(rng)};
    const Point2 p2{d2, p1.z + (-0.5 + u(rng)) * (d2 - d1)};
    const double D = d1 + (d2 - d1) * u(rng);
    const double zb = p1.z + (D - d1) * (p2.z - p1.z) / (d2 - d1);
    const auto cap = exactCurvature(s, {D, zb}, g);
    if (!cap) continue;
    const ForwardFrame f = ForwardFrame::of(s, g);
    const SegmentCaptures caps = exactCapturesOnSegment(f, cap->a, p1, p2);
    bool hit = false;
    for (int i = 0; i < caps.count; ++i) {
      hit = hit || std::fabs(caps.d[i] - D) < 1e-9 * (1.0 + std::fabs(cap->a) * D * D);
      // Every root returned is a capture with that a.
      const double zr = p1.z + (caps.d[i] - d1) * (p2.z - p1.z) / (d2 - d1);
      const auto back = exactCurvature(f, caps.d[i], zr);
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR(back->a, cap->a, 1e-8 * (1.0 + std::fabs(cap->a)));
    }
    EXPECT_TRUE(hit) << "trial " << trial << " D " << D << " a " << cap->a;
    ++checked;
  }
  EXPECT_GE(checked, 3000);
}

TEST(ExactCapturesOnSegment, NoCaptureBelowTheCriticalCurvature) {
  // a < -g / (2 vx^2): the path falls away faster than any capture allows.
  const State s{0.0, 1.0, 1.0, 0.0};
  const ForwardFrame f = ForwardFrame::of(s, g);
  const double a_crit = -g / 2.0;
  EXPECT_EQ(exactCapturesOnSegment(f, a_crit * 1.01, {0.0, 0.0}, {5.0, 0.0}).count, 0);
  EXPECT_EQ(exactCapturesOnSegment(f, a_crit * 0.99, {0.0, 0.0}, {5.0, 0.0}).count, 1);
  // Vertical segments have no foothold.
  EXPECT_EQ(exactCapturesOnSegment(f, 0.0, {0.3, 0.0}, {0.3, 0.5}).count, 0);
}

}  // namespace
}  // namespace footholds::capture
