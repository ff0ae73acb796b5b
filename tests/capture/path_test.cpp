#include "capture/path.h"

#include <gtest/gtest.h>

namespace footholds::capture {
namespace {

TEST(ParabolaPath, Eq15TangentToTheInitialVelocity) {
  const State s{1.0, 0.8, 1.0, -0.4};
  const ParabolaPath p = ParabolaPath::fromState(s, 2.5);
  EXPECT_DOUBLE_EQ(p.z(1.0), 0.8);
  EXPECT_DOUBLE_EQ(p.dz(1.0), -0.4);  // b = vz0 / vx0
  EXPECT_DOUBLE_EQ(p.ddz(1.7), 5.0);  // z'' = 2a
  EXPECT_NEAR(p.z(1.5), 2.5 * 0.25 - 0.4 * 0.5 + 0.8, 1e-15);
}

TEST(MirroredPath, ReflectsAboutX0) {
  const ParabolaPath p(1.5, 0.3, 0.0, 1.0);
  const MirroredPath m(p, 0.0);
  for (double x : {-0.7, -0.1, 0.4}) {
    EXPECT_DOUBLE_EQ(m.z(x), p.z(-x));
    EXPECT_DOUBLE_EQ(m.dz(x), -p.dz(-x));
    EXPECT_DOUBLE_EQ(m.ddz(x), p.ddz(-x));
  }
}

TEST(NipDynamics, Eq3AndEq4SatisfyThePathConstraintAndTheRodDirection) {
  // zdd = z' xdd + z'' xd^2 (paper eq. (2)), and the net force minus gravity is along the rod.
  const double g = 9.81;
  const ParabolaPath p(0.7, -0.2, 0.0, 0.9);
  const Point2 base{0.35, 0.05};
  for (double x : {-0.2, 0.0, 0.1, 0.3}) {
    for (double xd : {0.2, 1.0, 2.5}) {
      const double xdd = horizontalAcceleration(p, x, xd, base, g);
      const double zdd = verticalAcceleration(p, x, xd, base, g);
      EXPECT_NEAR(zdd, p.dz(x) * xdd + p.ddz(x) * xd * xd, 1e-12);
      // (xdd, zdd + g) is parallel to (x - xb, z - zb): their cross product vanishes.
      EXPECT_NEAR(xdd * (p.z(x) - base.z) - (zdd + g) * (x - base.x), 0.0, 1e-12);
    }
  }
  EXPECT_GT(pendulumDenominator(p, 0.0, base), 0.0);
}

}  // namespace
}  // namespace footholds::capture
