// A capture step replayed in a physics engine (DART 6, Debian's libdart-dev): the proof that a
// foothold the capture core calls feasible stops the robot when an independent contact solver,
// not the core's equations, decides whether the foot sticks, slips or lifts off.
//
// The robot (docs/ARCHITECTURE.md, "sim/"): a planar point mass (the CoM body, 50 kg) on a
// massless telescoping leg whose point foot is a 5 mm sphere on two prismatic joints (x, z),
// with a passive revolute joint at the foot's contact point and a prismatic joint along the
// leg. The terrain: each polyline segment a static box extruded 1 m across the push plane, its
// top face the segment, with the friction of the limits. DART's own collision detector
// (exact planar friction), gravity from the problem, a 0.1 ms step.
//
// The step, in two phases:
//  1. the swing (when there is one): the stance foot stands where the capture core put it,
//     the stance leg held rigid (pendulum: the leg's prismatic joint locked) or pushing with
//     the force that keeps the CoM's height (lip: m g L / (z - zs) along the leg) for the
//     candidate's swing time. The swing leg is massless, so its flight moves no mass: the foot
//     is set down on the foothold at the swing time (its way over the terrain is the core's
//     swing_clearance check) and the stance foot lifts off.
//  1b. for a plan of more than one step, each step between as the swing: the foot set down on
//     its foothold (the velocity along the new leg dropped, pendulum), the CoM moving about it
//     for the next swing time;
//  2. the capture: the leg on the foothold pushes with the paper's NIP law along the
//     candidate's parabola (eq. (3) with eq. (15)): F = m L (g + z''(x) xd^2) / h, h = (z -
//     zb) - (x - xb) z'(x), from the CoM's actual state in the engine.
// The replay ends at rest (speed under rest_speed within rest_distance of above the foothold),
// or when the CoM cannot come to rest any more (it passed the foothold, turned back, fell), the
// foot slipped or lifted off beyond recovery, or after max_time.
//
// Plain values in and out; DART stays inside replay.cpp.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "capture/swing.h"
#include "capture/types.h"

namespace footholds::sim {

/// One step to replay: the push, the swing (if any), the foothold and its capture path.
struct Step {
  capture::State push;  ///< the CoM's state at the push
  bool swing = false;   ///< a swing before the foot lands
  capture::SwingModel model = capture::SwingModel::kPendulum;
  capture::Point2 stance;    ///< the stance foot (with a swing)
  double swing_time = 0.0;   ///< [s] (with a swing)
  capture::Point2 foothold;  ///< where the step's foot lands
  double a = 0.0, b = 0.0;   ///< the capture path, eq. (15), from `touchdown`
  capture::State touchdown;  ///< the path's start (the push without a swing)
  /// The ground's normal at the foothold (its segment's); empty: the nearest segment's.
  std::optional<capture::Point2> foothold_normal;
  /// A plan of more than one step (capture/steps.h): the steps between, in order, each a
  /// foothold the CoM then moves about (as about the stance foot, the same model) for the next
  /// step's swing time; `foothold`, `a`, `b` and `touchdown` are then the last step's.
  struct Between {
    capture::Point2 foothold;
    double swing_time = 0.0;  ///< [s] of the swing that follows, about this foothold
  };
  std::vector<Between> between;
};

struct Options {
  double mass = 50.0;           ///< [kg] (the results are per unit weight)
  double foot_radius = 0.005;   ///< [m]
  double time_step = 1e-4;      ///< [s] DART loses orbital energy in proportion to it
  double max_time = 6.0;        ///< [s] after the touchdown
  double rest_speed = 0.05;     ///< [m/s]
  double rest_distance = 0.03;  ///< [m] horizontal, from above the foothold
  double max_slip = 0.005;      ///< [m] a foot that slid more has slipped
  double lift_off = 0.001;      ///< [m] a foot that rose more off its ground has lifted off
  double film_period = 0.005;   ///< [s] between the recorded frames

  /// @throws Error (usage) naming the field: time_step in [1e-6, 0.01] s, max_time in
  /// (0, 60] s, the others positive and finite.
  void validate() const;
};

/// A recorded frame: where the CoM and the foot in contact are.
struct Frame {
  double t = 0.0;
  capture::Point2 com, foot;
  bool swing = false;  ///< during the swing (the stance foot), else the step's foot
};

struct Result {
  bool captured = false;
  /// "rest", or why not: "slipped", "lifted_off", "stance_slipped", "stance_lifted_off",
  /// "overshot" (passed the foothold moving on), "fell_back" (turned back short of it),
  /// "fell" (the CoM came down to the foot's height), "timeout".
  std::string outcome;
  double time = 0.0;         ///< [s] after the push, when it came to rest (or the replay ended)
  double distance = 0.0;     ///< [m] horizontal, CoM from above the foothold, at that time
  double speed = 0.0;        ///< [m/s] the CoM's, at that time
  double max_slip = 0.0;     ///< [m] the largest slide of a foot in contact (both phases)
  double stance_slip = 0.0;  ///< [m] the stance foot's, during the swing
  double step_slip = 0.0;    ///< [m] the step's foot's, after touchdown
  /// The least force along the step's leg / weight, after touchdown (empty: no step ran).
  std::optional<double> min_leg_force_g;
  /// The same for the stance leg during the swing (empty: no swing, or one of no time).
  std::optional<double> min_stance_force_g;
  std::optional<capture::State> touchdown;  ///< the engine's CoM state when the foot landed
  /// A plan's: the engine's CoM state when each step after the first landed (the last is
  /// `touchdown`).
  std::vector<capture::State> touchdowns;
  std::vector<Frame> film;  ///< every film_period, and the last state
};

/// Replays one step on `terrain` (gravity g along -z, `friction` the coefficient of every
/// surface; empty: 100, unbounded in practice). @throws Error (usage) for a step that cannot
/// be set up (a non-finite value, a CoM not above the stance foot) or options out of range
/// (Options::validate). A CoM that lands at or below its foothold is replayed and falls.
Result replay(const capture::Terrain& terrain, double g, std::optional<double> friction,
              const Step& step, const Options& options = {});

/// Whether this build has the physics engine (always true where the library exists).
const char* engineName();

}  // namespace footholds::sim
