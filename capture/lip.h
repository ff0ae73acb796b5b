// Linear inverted pendulum (LIP) closed forms: the classic capture point results the exact
// solver must reproduce (docs/CAPTURE_MATH.md, "Classic results").
#pragma once

#include <cmath>
#include <optional>

#include "capture/types.h"

namespace footholds::capture {

/// Flat ground at height zb, horizontal CoM path: xi = x0 + vx0 sqrt((z0 - zb) / g).
/// Empty when the CoM is not above the ground (z0 <= zb). Valid for either sign of vx0.
inline std::optional<double> lipCapturePointFlat(const State& s, double zb, double g) {
  if (!(s.z > zb)) return std::nullopt;
  return s.x + s.vx * std::sqrt((s.z - zb) / g);
}

/// Paper eq. (11): straight CoM path of slope k = vz0 / vx0, ground at height xi_z:
/// xi = x0 + k vx0^2 / (2g) + vx0 sqrt((z0 - xi_z) / g + (k vx0 / (2g))^2).
/// Empty when vx0 = 0 or the root is not real. Written for vx0 > 0 as in the paper; for
/// vx0 < 0 the mirrored solution is returned (the sign of vx0 carries through the formula).
inline std::optional<double> lipCapturePointSloped(const State& s, double xi_z, double g) {
  if (s.vx == 0.0) return std::nullopt;
  const double k = s.vz / s.vx;
  const double t = k * s.vx / (2.0 * g);
  const double disc = (s.z - xi_z) / g + t * t;
  if (!(disc >= 0.0)) return std::nullopt;
  return s.x + k * s.vx * s.vx / (2.0 * g) + s.vx * std::sqrt(disc);
}

}  // namespace footholds::capture
