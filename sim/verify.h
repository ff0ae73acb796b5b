// `footholds verify` (docs/INTERFACES.md): replays chosen footholds of a foothold map or a
// capture problem in the physics engine (sim/replay.h) and reports whether the robot came to
// rest: verify.json (footholds.verify/1) and verify.png, a filmstrip of the recovery.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "capture/enumerate.h"
#include "capture/swing.h"
#include "capture/types.h"
#include "sim/replay.h"

namespace footholds::sim {

/// A candidate as its map (or the capture core, for a problem) gives it.
struct VerifyCandidate {
  long index = 0;  ///< in the map's (or the solved problem's) candidate list
  capture::Candidate candidate;
  std::vector<std::string> violations;
  std::optional<std::array<double, 3>> world;  ///< a map's: the foothold in the world frame
};

/// What verify replays: the terrain in the push plane, the push, the swing and the candidates.
struct VerifyInput {
  std::string path;  ///< the file read
  std::string kind;  ///< "map" (footholds.map/1) or "problem" (a capture problem, solved)
  capture::Terrain terrain;
  double gravity = capture::kDefaultGravity;
  std::optional<double> friction;  ///< limits.friction (empty: unbounded)
  capture::State push;
  bool swing = false;
  capture::SwingModel model = capture::SwingModel::kPendulum;
  capture::Point2 stance;
  std::vector<VerifyCandidate> candidates;
  std::optional<long> chosen;       ///< capture.chosen's index
  capture::CaptureOptions options;  ///< the problem's (a plan's steps are found again with it)
};

/// Reads RUN_DIR (its footholds.json), a footholds.map/1 file, or a capture problem file (then
/// solved by the capture core as `footholds capture` solves it). @throws Error: input (missing,
/// malformed, a document of another kind), usage (a problem's invalid values).
VerifyInput loadVerifyInput(const std::string& path);

enum class Selection { kChosen, kCandidate, kAllFeasible, kAll, kPlan };
const char* selectionName(Selection s);

/// The indices to replay. kCandidate: `index`, a usage Error when out of range. kChosen: the
/// map's chosen step (none: empty). kAllFeasible: every feasible candidate. kAll: every one.
/// kPlan: `index`, a usage Error unless its plan takes more than one step (max_steps > 1).
std::vector<long> selectCandidates(const VerifyInput& input, Selection selection,
                                   std::optional<long> index);

/// The step of candidate `c` of `input`, for replay().
Step stepOf(const VerifyInput& input, const VerifyCandidate& c);
/// Candidate `c`'s plan of more than one step (capture/steps.h) for replay(): its foothold and
/// the plan's later ones but the last as steps between, the last step's capture path as the
/// capture core finds it from the touchdown the core predicts there. @throws Error (usage)
/// for a candidate without such a plan.
Step planOf(const VerifyInput& input, const VerifyCandidate& c);

struct Replayed {
  const VerifyCandidate* candidate = nullptr;
  Result result;
};

/// The footholds.verify/1 document (pretty JSON, trailing newline). `note`: why nothing was
/// replayed, or empty.
std::string verifyJson(const VerifyInput& input, Selection selection, const Options& options,
                       const std::vector<Replayed>& replayed, const std::string& note);

/// verify.png: the first replayed candidate's recovery, a stick figure every 50 ms over the
/// terrain with its CoM trace, and the other replayed candidates' CoM traces (green: came to
/// rest, grey: did not). PNG bytes.
std::vector<unsigned char> filmstripPng(const VerifyInput& input,
                                        const std::vector<Replayed>& replayed, int width,
                                        int height);

}  // namespace footholds::sim
