// The capture atlas (`footholds atlas`, docs/INTERFACES.md): for one CoM position, the
// footholds of every push direction and speed of a set at once. The cloud is loaded,
// filtered and fused once, over the union of the directions' corridors; each direction's push
// plane is sliced and simplified once; each (direction, speed) is one capture problem on that
// terrain (paper Algorithm 3, state x0 = 0, z0 = CoM height, vx0 = speed, vz0 = vz).
// Outputs: atlas.json (footholds.atlas/1), a raster of layers for planners (16-bit PNG +
// raster.json header), a PLY point set of every feasible foothold, atlas.png, polar.png and
// atlas.html (a page to explore the pushes: atlas_page.h).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "capture/enumerate.h"
#include "perception/perception.h"
#include "pipeline/capture_io.h"
#include "pipeline/config.h"
#include "pipeline/run.h"
#include "terrain2d/simplify.h"

namespace footholds::pipeline {

/// `n` directions evenly spaced from +x counter-clockwise: (cos 2 pi i / n, sin 2 pi i / n).
/// @throws Error (usage) unless 1 <= n <= 3600.
std::vector<std::pair<double, double>> evenDirections(int n);

/// "MIN:MAX:STEP" (m/s): MIN, MIN + STEP, ... up to MAX (included when it falls on the grid
/// within rounding), each computed as MIN + i STEP. A single number is one speed.
/// @throws Error (usage) naming --speeds for anything else, non-positive or absurd values.
std::vector<double> parseSpeeds(const std::string& text);

/// "DX,DY;DX,DY;...": directions, normalised. @throws Error (usage) naming --direction-list.
std::vector<std::pair<double, double>> parseDirectionList(const std::string& text);

struct AtlasRequest {
  std::string cloud;
  perception::Vec3 com;
  /// Horizontal push directions (normalised by the push plane), at least one, distinct.
  std::vector<std::pair<double, double>> directions;
  std::vector<double> speeds;  ///< horizontal push speeds [m/s], > 0
  double vz = 0.0;             ///< the CoM's vertical velocity, the same for every push [m/s]
  std::optional<perception::Vec3> sensor_origin;
  /// With a swing (config.capture.swing): the stance foot and the swing foot's start in the
  /// world (default: the terrain point below the CoM of each push plane; the stance foot).
  std::optional<perception::Vec3> stance, swing_start;
  std::optional<perception::BagQuery> bag;
  Config config;  ///< atlas.raster_resolution: the raster's cell size
  /// Carve free space by ray casting (for a saved map, --save-octomap). Off, the occupied
  /// voxels and so every push are the same, and fusing costs far less.
  bool carve_free_space = false;
};

/// One direction: its push plane, slice and terrain.
struct AtlasDirection {
  std::pair<double, double> given;  ///< the direction as requested
  perception::PushPlane plane;      ///< through the CoM, at the first speed
  perception::PlaneSlice slice;
  terrain2d::SimplifyStats simplify;
  capture::Terrain terrain;
  capture::VertexUncertainty vertex_uncertainty;
  terrain2d::InferredTerrain inferred;  ///< the terrain's inferred ground (bridged gaps)
  double simplify_ms = 0.0, capture_ms = 0.0;
};

/// One (direction, speed): the capture problem's result, as footholds.map/1 has it.
struct AtlasPush {
  int direction = 0;                           ///< index into Atlas::directions
  int speed = 0;                               ///< index into Atlas::speeds
  std::vector<capture::Candidate> candidates;  ///< plane coordinates (s, z)
  std::optional<capture::TerrainCapture> straight_path;
  capture::StepChoice choice;        ///< the closest and the most robust feasible candidates
  std::optional<SwingReport> swing;  ///< with a swing
  int feasible = 0;
  /// With capture.max_steps > 1: the least steps over the push's candidates (0: none within
  /// max_steps), the candidates' own in `candidates` (capture/steps.h).
  int min_steps = 0;
};

/// A square grid around the CoM (world x, y), the CoM at the centre of its middle cell, row 0
/// at the lowest y; a cell [x, x + resolution) x [y, y + resolution) holds what the atlas's
/// feasible footholds inside it say (a foothold on a boundary is in the cell of larger
/// index). Cells without a feasible foothold hold NaN (speeds) and 0 (directions); elevation
/// is NaN where no terrain was drawn.
struct AtlasRaster {
  double origin_x = 0.0, origin_y = 0.0;  ///< world position of cell (0, 0)'s lower-left corner
  double resolution = 0.02;               ///< cell edge [m]
  int width = 0, height = 0;              ///< cells along x, along y
  std::vector<float> min_speed;  ///< the slowest push a foothold in the cell captures [m/s]
  std::vector<float> max_speed;  ///< the fastest [m/s]
  std::vector<std::uint16_t> directions;  ///< how many directions have a feasible foothold
  /// The height of the atlas's terrain: each direction's polylines along its push line (the
  /// highest where lines meet) [m].
  std::vector<float> elevation;
  /// With capture.max_steps > 1: the least steps that stop the robot from a first foothold in
  /// the cell, over every push of the atlas (0: none; empty with max_steps 1).
  std::vector<std::uint16_t> steps;
  [[nodiscard]] std::size_t index(int col, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(col);
  }
  /// The cell holding world (x, y), or false outside the raster.
  bool cellOf(double x, double y, int* col, int* row) const;
};

/// A feasible foothold for a queried push (world frame).
struct AtlasFoothold {
  std::array<double, 3> world{};
  double com_height = 0.0;  ///< gamma [m]
  double a = 0.0, b = 0.0;  ///< its CoM path, paper eq. (15), in the push plane
  int direction = 0;        ///< the computed direction it was solved on
};

struct AtlasQuery {
  /// True when the velocity's direction is one of the atlas's (within 1e-9 rad): the
  /// footholds are exactly those of a run with that velocity. Otherwise they are those of
  /// the two computed directions on either side, each solved at the queried speed along its
  /// own push plane: an approximation of the queried direction's, by its neighbours.
  bool exact = false;
  double angle_offset = 0.0;  ///< radians from the queried direction to the nearest computed one
  std::vector<AtlasFoothold> footholds;
};

struct Atlas {
  perception::PerceptionResult perception;  ///< the shared stages (load, frame, filter, fuse)
  perception::PerceptionOptions perception_options;
  std::vector<AtlasDirection> directions;
  std::vector<double> speeds;
  double vz = 0.0;
  capture::CaptureOptions capture_options;
  std::optional<perception::Vec3> stance, swing_start;  ///< with a swing, in the world
  std::vector<AtlasPush> pushes;  ///< direction-major: push(i, j) = pushes[i * speeds + j]
  AtlasRaster raster;
  std::vector<std::string> warnings;  ///< the shared ones, then each direction's (prefixed)
  double simplify_ms = 0.0, capture_ms = 0.0, raster_ms = 0.0, report_ms = 0.0;
  std::size_t step_pairs = 0;      ///< with max_steps > 1: the pairs of footholds examined
  Image atlas_image, polar_image;  ///< atlas.png (world top view), polar.png

  [[nodiscard]] const AtlasPush& push(std::size_t direction, std::size_t speed) const {
    return pushes[direction * speeds.size() + speed];
  }
  [[nodiscard]] int feasibleCount() const {
    int n = 0;
    for (const AtlasPush& p : pushes) n += p.feasible;
    return n;
  }
  [[nodiscard]] double totalMs() const;
  /// The 2D capture problem of direction i at a speed (any speed, not only the atlas's).
  [[nodiscard]] CaptureProblem problem(std::size_t direction, double speed) const;
  /// Feasible footholds for a push with horizontal velocity (vx, vy) (and the atlas's vz),
  /// solved exactly on the stored terrain of the computed direction(s) (see AtlasQuery).
  /// @throws Error (usage) for a zero or non-finite velocity.
  [[nodiscard]] AtlasQuery feasibleFootholds(double vx, double vy) const;
};

/// Builds the atlas in memory from an input already loaded (a cloud, or an occupancy map a
/// planner fused itself); nothing is written. `load_ms`: how long loading took (timings).
/// @throws Error: input, usage (bad request or config).
Atlas buildAtlas(const perception::LoadedInput& input, double load_ms, const AtlasRequest& request,
                 bool images);

/// Loads request.cloud, then buildAtlas (images as config.report.images).
Atlas buildAtlas(const AtlasRequest& request);

/// The footholds.atlas/1 document (compact JSON, trailing newline).
std::string atlasJson(const AtlasRequest& request, const Atlas& atlas);

/// Writes atlasJson's bytes to `out`, one push at a time.
void writeAtlasJson(std::ostream& out, const AtlasRequest& request, const Atlas& atlas);

/// The most candidates an atlas holds over all its pushes (as one run's capture grid): about
/// 150 MB of candidates, written one push at a time.
inline constexpr std::size_t kMaxAtlasCandidates = 2'000'000;

/// The most pairs of footholds the plans of all an atlas's pushes may examine with
/// capture.max_steps > 1 (capture/steps.h; each push at most capture::kMaxStepPairs): about
/// 20 s of work.
inline constexpr std::size_t kMaxAtlasStepPairs = 1'000'000'000;

/// The raster header (footholds.raster/1, pretty JSON) for layer files named raster_<layer>.png.
std::string rasterJson(const Atlas& atlas);

/// The PLY (binary little-endian) point set of every feasible foothold of every push.
std::string atlasPly(const Atlas& atlas);

/// Writes atlas.json, raster.json, raster_{min_speed,max_speed,directions,elevation}.png,
/// atlas.ply and (with images) atlas.png, polar.png and atlas.html into `dir` as one set
/// (writeOutputSet): atlas.json last, nothing changed when a file cannot be written; without
/// images an earlier set's atlas.png, polar.png and atlas.html are removed. @throws Error
/// (input) when the directory is unusable or a file cannot be written.
void writeAtlasOutputs(const std::string& dir, const AtlasRequest& request, const Atlas& atlas);

}  // namespace footholds::pipeline
