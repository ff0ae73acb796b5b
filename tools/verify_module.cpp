// footholds-verify.so: `footholds verify` (tools/verify.h).
#include <algorithm>
#include <cmath>
#include <ostream>

#include "common/error.h"
#include "pipeline/files.h"
#include "sim/verify.h"
#include "tools/verify.h"

namespace footholds::tools {
namespace {

/// The most engine steps one verify may take (about an hour at 2-3 us a step).
constexpr double kMaxEngineSteps = 1e9;

/// Keeps every `every`-th frame and the last.
void thinFilm(std::vector<sim::Frame>& film, std::size_t every) {
  std::vector<sim::Frame> kept;
  for (std::size_t i = 0; i < film.size(); ++i)
    if (i % every == 0 || i + 1 == film.size()) kept.push_back(film[i]);
  film.swap(kept);
}

int runVerify(const VerifyArgs& args, std::ostream& err) {
  if (!std::isfinite(args.time_step) || args.time_step < 1e-6 || args.time_step > 1e-2)
    throw Error(ErrorKind::kUsage, "--time-step must be in [1e-6, 0.01] s");
  const int picked = (args.candidate ? 1 : 0) + (args.all_feasible ? 1 : 0) + (args.all ? 1 : 0) +
                     (args.plan ? 1 : 0);
  if (picked > 1)
    throw Error(ErrorKind::kUsage,
                "--chosen, --candidate, --plan, --all-feasible and --all exclude each other");
  const sim::Selection selection = args.plan           ? sim::Selection::kPlan
                                   : args.candidate    ? sim::Selection::kCandidate
                                   : args.all_feasible ? sim::Selection::kAllFeasible
                                   : args.all          ? sim::Selection::kAll
                                                       : sim::Selection::kChosen;
  const sim::VerifyInput input = sim::loadVerifyInput(args.input);
  const std::vector<long> picks =
      sim::selectCandidates(input, selection, args.plan ? args.plan : args.candidate);
  sim::Options options;
  options.time_step = args.time_step;
  // The engine's work, refused at once when absurd: each replay runs up to its swing time plus
  // max_time in steps of time_step.
  double steps = 0.0;
  for (long k : picks)
    steps +=
        (input.candidates[static_cast<std::size_t>(k)].candidate.swing_time + options.max_time) /
        options.time_step;
  if (steps > kMaxEngineSteps)
    throw Error(ErrorKind::kUsage,
                std::to_string(picks.size()) + " replay(s) could take " +
                    std::to_string(static_cast<long long>(steps)) +
                    " engine steps (more than 1e9, hours): select fewer candidates (--chosen, "
                    "--candidate K) or a longer --time-step");
  std::vector<sim::Replayed> replayed;
  replayed.reserve(picks.size());
  for (long k : picks) {
    const sim::VerifyCandidate& c = input.candidates[static_cast<std::size_t>(k)];
    const sim::Step step =
        selection == sim::Selection::kPlan ? sim::planOf(input, c) : sim::stepOf(input, c);
    replayed.push_back(
        {&c, sim::replay(input.terrain, input.gravity, input.friction, step, options)});
    // The picture draws the first replay's frames and the others' traces: those keep a frame
    // every 50 ms (and their last), so that many replays hold little memory.
    if (replayed.size() > 1) thinFilm(replayed.back().result.film, 10);
  }
  std::string note;
  if (picks.empty()) {
    const long feasible = static_cast<long>(
        std::count_if(input.candidates.begin(), input.candidates.end(),
                      [](const sim::VerifyCandidate& c) { return c.candidate.feasible(); }));
    note = feasible == 0 ? "no feasible candidate in '" + input.path + "': nothing to replay"
                         : "no candidate selected: nothing to replay";
  }
  std::vector<pipeline::OutputFile> files;
  if (!args.no_images && !replayed.empty())
    files.push_back({"verify.png", [&] {
                       const std::vector<unsigned char> png =
                           sim::filmstripPng(input, replayed, 1280, 720);
                       return std::string(png.begin(), png.end());
                     }()});
  files.push_back({"verify.json", sim::verifyJson(input, selection, options, replayed, note)});
  pipeline::writeOutputSet(args.out, files, {"verify.png", "verify.json"});
  if (!args.quiet) {
    if (!note.empty()) {
      err << "footholds: verify: " << note << " -> " << args.out << "/verify.json\n";
    } else {
      long captured = 0;
      for (const sim::Replayed& r : replayed) captured += r.result.captured ? 1 : 0;
      err << "footholds: verify: " << sim::engineName() << ", " << replayed.size()
          << " candidate(s) replayed, " << captured << " came to rest -> " << args.out << "\n";
    }
  }
  return 0;
}

}  // namespace
}  // namespace footholds::tools

extern "C" {
__attribute__((visibility("default"))) int footholds_verify_main(
    const footholds::tools::VerifyArgs& args, std::ostream& err) {
  return footholds::tools::runVerify(args, err);
}
#ifndef FOOTHOLDS_VERIFY_LINKED
__attribute__((visibility("default"))) extern const char* const footholds_cloud_version;
const char* const footholds_cloud_version = FOOTHOLDS_VERSION;
#endif
}
