// N-step capture (docs/CAPTURE_MATH.md, "Capture in more than one step"): a push too hard
// for one step is stopped in two or three, each step slowing the robot down. After stepping
// on a foothold that does not capture, the CoM moves about it, under the swing model (swing.h:
// pendulum or lip), for the next step's swing time; then the next foot lands, and so on; the
// last step must be a feasible one-step capture (enumerate.h) from its touchdown state. Each
// later swing starts from its stance foot (a step's length, swing.max_step, is measured from
// the foot the CoM moves about). A step between is checked as every leg: the stance leg during
// its swing (never pulling, inside the friction cone), its length at touchdown, the swing
// foot's way (clearance), the step length, the foothold's slope and edge margin. The states at
// the touchdowns are exact (the fall's closed form, or its Taylor series to rounding).
//
// Plain values, no I/O: the capture core.
#pragma once

#include <cstddef>
#include <vector>

#include "capture/enumerate.h"
#include "capture/terrain_index.h"
#include "capture/types.h"

namespace footholds::capture {

/// The most pairs of footholds (a step, and a grid point looked at for the next step) one
/// problem's plans may examine: beyond it the search is refused (a usage Error naming
/// swing.max_step and capture.resolution) after a few seconds, not run for minutes. Three
/// steps over a long terrain without a step length limit reach it.
inline constexpr std::size_t kMaxStepPairs = 200'000'000;

/// Fills each candidate's `steps`, `next`, `second_lo` and `second_hi` (enumerate.h) for a
/// problem with opt.max_steps > 1: a feasible candidate takes 1 step; an infeasible one that
/// can be stepped on takes the least steps of the plans that start with it, 0 when none
/// within max_steps. One-step results are never changed. `candidates` are
/// enumerateCandidates(terrain, s, opt). Returns the pairs of footholds examined (a step, and a
/// grid point looked at for the next step). @throws Error (usage) for invalid options, or a
/// search beyond kMaxStepPairs.
std::size_t planSteps(const TerrainIndex& terrain, const State& s, const CaptureOptions& opt,
                      std::vector<Candidate>& candidates);

/// The least steps (1 .. opt.max_steps) that bring the robot from the push state `s` (the
/// swing of opt.swing: its stance foot and start, resolved as enumerateCandidates does) to
/// rest; 0 when none within max_steps. Every step's foothold is looked for among the candidate
/// grid's points within reach (swing.max_step of the swing's start, or all the terrain) and
/// the ends of that reach on each segment; with `straight_paths` the last step captures only
/// on the straight path (Algorithm 1 with a = 0: the linear pendulum's instantaneous capture
/// point on level ground) and needs a fixed swing time. @throws Error (usage) as above.
int leastSteps(const TerrainIndex& terrain, const State& s, const CaptureOptions& opt,
               bool straight_paths = false);

}  // namespace footholds::capture
