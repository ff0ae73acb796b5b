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

int runVerify(const VerifyArgs& args, std::ostream& err) {
  if (!std::isfinite(args.time_step) || args.time_step < 1e-6 || args.time_step > 1e-2)
    throw Error(ErrorKind::kUsage, "--time-step must be in [1e-6, 0.01] s");
  const int picked = (args.candidate ? 1 : 0) + (args.all_feasible ? 1 : 0) + (args.all ? 1 : 0);
  if (picked > 1)
    throw Error(ErrorKind::kUsage,
                "--chosen, --candidate, --all-feasible and --all exclude each other");
  const sim::Selection selection = args.candidate      ? sim::Selection::kCandidate
                                   : args.all_feasible ? sim::Selection::kAllFeasible
                                   : args.all          ? sim::Selection::kAll
                                                       : sim::Selection::kChosen;
  const sim::VerifyInput input = sim::loadVerifyInput(args.input);
  const std::vector<long> picks = sim::selectCandidates(input, selection, args.candidate);
  sim::Options options;
  options.time_step = args.time_step;
  std::vector<sim::Replayed> replayed;
  replayed.reserve(picks.size());
  for (long k : picks) {
    const sim::VerifyCandidate& c = input.candidates[static_cast<std::size_t>(k)];
    replayed.push_back({&c, sim::replay(input.terrain, input.gravity, input.friction,
                                        sim::stepOf(input, c), options)});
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
