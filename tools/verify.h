// `footholds verify` (docs/INTERFACES.md): the replay of footholds in the physics engine. It
// lives in a module of its own, footholds-verify.so (DART, OpenCV), loaded only for it; a build
// without DART has no such module and the command says so.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>

namespace footholds::tools {

struct VerifyArgs {
  std::string input, out;
  std::optional<long> candidate;  ///< --candidate K
  std::optional<long> plan;       ///< --plan K: candidate K's plan of more than one step
  bool all_feasible = false;      ///< --all-feasible
  bool all = false;               ///< --all
  bool no_images = false;         ///< --no-images: verify.json only
  bool quiet = false;
  double time_step = 1e-4;  ///< --time-step [s]
};

using VerifyMain = int (*)(const VerifyArgs& args, std::ostream& err);
inline constexpr const char* kVerifyMainSymbol = "footholds_verify_main";

}  // namespace footholds::tools
