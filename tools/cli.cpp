#include "tools/cli.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "capture/error.h"
#include "pipeline/capture_io.h"
#include "pipeline/files.h"

namespace footholds::tools {
namespace {

/// One line: newlines in library messages would break the "one error line" contract.
std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

/// Parses "A,B,..." into exactly n finite numbers. @throws Error (usage) naming the flag.
std::vector<double> parseNumbers(const std::string& text, std::size_t n, const std::string& flag,
                                 const std::string& form) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(d)) {
      throw Error(ErrorKind::kUsage, flag + " expects " + form + " (got '" + text + "')");
    }
    v.push_back(d);
  }
  if (v.size() != n || (!text.empty() && text.back() == ',')) {
    throw Error(ErrorKind::kUsage, flag + " expects " + form + " (got '" + text + "')");
  }
  return v;
}

struct CaptureArgs {
  std::string problem;
  std::string method;
  std::optional<double> curvature;
  std::string target;
  std::string output;
};

int runCapture(const CaptureArgs& args, std::ostream& out) {
  pipeline::CaptureProblem problem = pipeline::loadCaptureProblem(args.problem);
  if (!args.method.empty()) problem.options.method = capture::parseMethod(args.method);
  pipeline::CaptureRequest request;
  if (args.curvature) {
    if (!std::isfinite(*args.curvature))
      throw Error(ErrorKind::kUsage, "--curvature must be a finite number");
    request.curvature = args.curvature;
  }
  if (!args.target.empty()) {
    const std::vector<double> t = parseNumbers(args.target, 2, "--target", "X,Z");
    request.target = capture::Point2{t[0], t[1]};
  }
  const pipeline::CaptureReport report = pipeline::solveCaptureProblem(problem, request);
  const std::string doc = pipeline::captureResultJson(problem, request, report);
  if (args.output.empty()) {
    out << doc;
  } else {
    pipeline::writeFileAtomically(args.output, doc);
  }
  return 0;
}

}  // namespace

int runCli(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{
      "footholds: capture-point footholds for a pushed legged robot, from recorded "
      "point clouds"};
  app.set_version_flag("--version", std::string("footholds ") + FOOTHOLDS_VERSION);
  app.require_subcommand(1);

  CaptureArgs cap;
  CLI::App* capture = app.add_subcommand(
      "capture", "Capture points on a 2D polygonal terrain (the capture core alone); JSON out");
  capture->add_option("problem", cap.problem, "Problem file (JSON, see INTERFACES.md)")->required();
  capture->add_option("--method", cap.method, "exact (default) or shooting");
  CLI::Option* curvature = capture->add_option(
      "--curvature", cap.curvature, "Also find the capture point of the path with this a");
  CLI::Option* target =
      capture->add_option("--target", cap.target, "Also find the a that captures at X,Z");
  curvature->excludes(target);
  capture->add_option("--output", cap.output, "Write the result here instead of stdout");

  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
      return app.exit(e, out, err);
    } catch (const CLI::CallForAllHelp& e) {
      return app.exit(e, out, err);
    } catch (const CLI::CallForVersion& e) {
      return app.exit(e, out, err);
    } catch (const CLI::ParseError& e) {
      err << "footholds: error: " << oneLine(e.what()) << " (see footholds --help)\n";
      return static_cast<int>(ErrorKind::kUsage);
    }
    if (capture->parsed()) return runCapture(cap, out);
    err << "footholds: error: no command given (see footholds --help)\n";
    return static_cast<int>(ErrorKind::kUsage);
  } catch (const Error& e) {
    err << "footholds: error: " << oneLine(e.what()) << "\n";
    return e.exitCode();
  } catch (const std::exception& e) {
    err << "footholds: error: internal error (a bug, please report it): " << oneLine(e.what())
        << "\n";
    return static_cast<int>(ErrorKind::kInternal);
  }
}

}  // namespace footholds::tools
