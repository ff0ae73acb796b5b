// The footholds Python module (pybind11): the capture core, the whole run, the capture atlas and
// the loaders, on numpy arrays and Python dicts. Each call returns the same JSON document as the
// matching CLI command (parsed into a dict); the GIL is released while the work runs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "perception/point_cloud.h"
#include "pipeline/atlas.h"
#include "pipeline/capture_io.h"
#include "pipeline/config.h"
#include "pipeline/run.h"

namespace py = pybind11;
using footholds::Error;
using footholds::ErrorKind;
namespace perception = footholds::perception;
namespace pipeline = footholds::pipeline;

namespace {

py::object jsonLoads(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}
/// A dict as JSON text. What JSON cannot hold (a set, a numpy scalar, NaN, nesting too deep
/// for Python's encoder) is a ValueError naming `what`, as every other bad argument.
std::string jsonDumps(const py::object& obj, const char* what) {
  try {
    return py::module_::import("json")
        .attr("dumps")(obj, py::arg("allow_nan") = false)
        .cast<std::string>();
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_TypeError) && !e.matches(PyExc_ValueError) &&
        !e.matches(PyExc_RecursionError) && !e.matches(PyExc_OverflowError))
      throw;
    const std::string why = e.matches(PyExc_RecursionError) ? "it is nested too deep" : e.what();
    throw Error(ErrorKind::kUsage, std::string(what) + " is not a JSON document: " + why);
  }
}

perception::Vec3 vec3(const py::object& v, const char* what) {
  std::vector<double> a;
  try {
    a = v.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    throw Error(ErrorKind::kUsage, std::string(what) + " must be three numbers");
  }
  if (a.size() != 3 || !std::isfinite(a[0]) || !std::isfinite(a[1]) || !std::isfinite(a[2]))
    throw Error(ErrorKind::kUsage, std::string(what) + " must be three finite numbers");
  return {a[0], a[1], a[2]};
}

/// A configuration: None (the defaults), a dict (the YAML document as a mapping) or a path.
pipeline::Config config(const py::object& c) {
  if (c.is_none()) return {};
  if (py::isinstance<py::str>(c)) return pipeline::loadConfig(c.cast<std::string>());
  if (py::isinstance<py::dict>(c)) return pipeline::parseConfig(jsonDumps(c, "config"), "config");
  throw Error(ErrorKind::kUsage, "config must be None, a dict or a path to a YAML file");
}

/// An N x 3 array of points as the loaders' input (float32, as every loader reads x, y, z).
perception::LoadedInput cloudInput(const py::array& points) {
  const py::array_t<float, py::array::c_style | py::array::forcecast> a(points);
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw Error(ErrorKind::kUsage, "points must be an array of shape (N, 3)");
  std::vector<perception::Point3f> pts(static_cast<std::size_t>(a.shape(0)));
  const float* p = a.data();
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = {p[3 * i], p[3 * i + 1], p[3 * i + 2]};
  if (pts.empty()) throw Error(ErrorKind::kInput, "points: the cloud is empty (0 points)");
  perception::LoadedInput in;
  in.path = "<numpy>";
  in.format = "numpy";
  in.points = pts.size();
  in.cloud = perception::PointCloud(pts);
  return in;
}

py::dict capture(const py::dict& problem, const std::optional<std::string>& method,
                 const std::optional<double>& curvature,
                 const std::optional<std::pair<double, double>>& target) {
  pipeline::CaptureProblem p =
      pipeline::parseCaptureProblem(jsonDumps(problem, "problem"), "problem");
  if (method) p.options.method = footholds::capture::parseMethod(*method);
  pipeline::CaptureRequest request;
  if (curvature) {
    if (!std::isfinite(*curvature)) throw Error(ErrorKind::kUsage, "curvature must be finite");
    request.curvature = curvature;
  }
  if (target) request.target = footholds::capture::Point2{target->first, target->second};
  std::string doc;
  {
    py::gil_scoped_release release;
    const pipeline::CaptureReport report = pipeline::solveCaptureProblem(p, request);
    doc = pipeline::captureResultJson(p, request, report);
  }
  return jsonLoads(doc);
}

py::dict run(const py::array& points, const py::object& com, const py::object& vel,
             const py::object& sensor_origin, const py::object& cfg,
             const std::optional<std::pair<double, double>>& direction, const py::object& stance,
             const py::object& swing_start) {
  pipeline::RunRequest req;
  req.cloud = "<numpy>";
  req.com = vec3(com, "com");
  req.vel = vec3(vel, "vel");
  if (!sensor_origin.is_none()) req.sensor_origin = vec3(sensor_origin, "sensor_origin");
  req.direction = direction;
  req.config = config(cfg);
  req.config.report.images = false;  // the map only: images are the CLI's files
  if (!stance.is_none()) req.stance = vec3(stance, "stance");
  if (!swing_start.is_none()) req.swing_start = vec3(swing_start, "swing_start");
  const perception::LoadedInput in = cloudInput(points);
  std::string doc;
  {
    py::gil_scoped_release release;
    (void)perception::PushPlane::make(req.com, req.vel, req.direction);
    const pipeline::RunResult r = pipeline::runPipeline(in, 0.0, req);
    doc = pipeline::footholdsMapJson(req, r);
  }
  return jsonLoads(doc);
}

py::dict atlas(const py::array& points, const py::object& com, const std::vector<double>& speeds,
               int directions, double vz, const py::object& sensor_origin, const py::object& cfg,
               const py::object& stance, const py::object& swing_start) {
  pipeline::AtlasRequest req;
  req.cloud = "<numpy>";
  req.com = vec3(com, "com");
  req.speeds = speeds;
  req.directions = pipeline::evenDirections(directions);
  req.vz = vz;
  if (!sensor_origin.is_none()) req.sensor_origin = vec3(sensor_origin, "sensor_origin");
  req.config = config(cfg);
  if (!stance.is_none()) req.stance = vec3(stance, "stance");
  if (!swing_start.is_none()) req.swing_start = vec3(swing_start, "swing_start");
  const perception::LoadedInput in = cloudInput(points);
  std::string doc;
  {
    py::gil_scoped_release release;
    const pipeline::Atlas a = pipeline::buildAtlas(in, 0.0, req, /*images=*/false);
    doc = pipeline::atlasJson(req, a);
  }
  return jsonLoads(doc);
}

py::array_t<float> loadCloud(const std::string& path, const std::optional<std::string>& topic,
                             const std::optional<double>& time,
                             const std::optional<std::size_t>& message) {
  if (time && !std::isfinite(*time))
    throw Error(ErrorKind::kUsage, "time must be a finite number of seconds");
  std::vector<perception::Point3f> pts;
  {
    py::gil_scoped_release release;
    std::optional<perception::BagQuery> q;
    if (topic || time || message) q = perception::BagQuery{topic.value_or(""), time, message};
    const perception::LoadedInput in = perception::loadInput(path, q ? &*q : nullptr);
    if (!in.cloud)
      throw Error(ErrorKind::kUsage, "'" + path + "' is an occupancy map, not a point cloud");
    pts = in.cloud->points();
  }
  py::array_t<float> out({static_cast<py::ssize_t>(pts.size()), py::ssize_t{3}});
  float* o = out.mutable_data();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    o[3 * i] = pts[i].x;
    o[3 * i + 1] = pts[i].y;
    o[3 * i + 2] = pts[i].z;
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(footholds, m) {
  m.doc() =
      "footholds: capture-point footholds for a pushed legged robot (Ramos & Hauser's "
      "generalized Capture Point), from point clouds. Each function returns the JSON document "
      "of the matching CLI command as a dict.";
  m.attr("__version__") = FOOTHOLDS_VERSION;
  static py::exception<Error> input_error(m, "InputError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      if (e.kind() == ErrorKind::kUsage) {
        PyErr_SetString(PyExc_ValueError, e.what());
      } else if (e.kind() == ErrorKind::kInput) {
        input_error(e.what());
      } else {
        PyErr_SetString(PyExc_RuntimeError, e.what());
      }
    }
  });
  m.def("capture", &capture, py::arg("problem"), py::kw_only(), py::arg("method") = py::none(),
        py::arg("curvature") = py::none(), py::arg("target") = py::none(),
        "The capture problem document (as `footholds capture` reads it) -> the "
        "footholds.capture/1 document. method: 'exact' or 'shooting'; curvature: Algorithm 1 "
        "for that CoM path; target: (x, z), Algorithm 2.");
  m.def("run", &run, py::arg("points"), py::arg("com"), py::arg("vel"),
        py::arg("sensor_origin") = py::none(), py::arg("config") = py::none(), py::kw_only(),
        py::arg("direction") = py::none(), py::arg("stance") = py::none(),
        py::arg("swing_start") = py::none(),
        "An (N, 3) array of points in the z-up world frame, the CoM and its velocity -> the "
        "footholds.map/1 document of `footholds run` (without images). config: None, a dict "
        "(the YAML configuration as a mapping) or a path; its `swing` section gives a swing, "
        "stance and swing_start (world (x, y, z)) its feet.");
  m.def("atlas", &atlas, py::arg("points"), py::arg("com"), py::arg("speeds"), py::kw_only(),
        py::arg("directions") = 36, py::arg("vz") = 0.0, py::arg("sensor_origin") = py::none(),
        py::arg("config") = py::none(), py::arg("stance") = py::none(),
        py::arg("swing_start") = py::none(),
        "The capture atlas of `footholds atlas` for N even push directions and the listed "
        "speeds -> the footholds.atlas/1 document (a swing as for run).");
  m.def("load_cloud", &loadCloud, py::arg("path"), py::kw_only(), py::arg("topic") = py::none(),
        py::arg("time") = py::none(), py::arg("message") = py::none(),
        "A cloud file (.pcd, .ply) or one message of a recording (.bag, .mcap, .db3, a rosbag2 "
        "folder; with topic and time or message) -> an (N, 3) float32 array, as loaded (its own "
        "frame).");
}
