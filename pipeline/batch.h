// Batch runs over a recording (`footholds batch`): a CSV manifest of runs, each written into
// its own sub-folder exactly as `footholds run` writes, in parallel, resumable after a crash or
// kill at any moment, and splittable into shards for a cluster's job array.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/run.h"

namespace footholds::pipeline {

/// One run of a manifest.
struct ManifestRow {
  std::size_t index = 0;  ///< 0-based among the data rows (stable across shards)
  std::size_t line = 0;   ///< line in the manifest, for messages
  std::string id;         ///< sub-folder name: the `name` column, or run-NNNN
  RunRequest request;     ///< config left at the defaults when `config` is empty
  std::string config;     ///< configuration file of this run (loaded when it runs)
  std::string signature;  ///< the manifest line as written (--resume compares it)
  /// The frame columns (pose_*, up_*, level), in place of the config's `frame` section.
  std::optional<perception::FrameOptions> frame;
  /// The swing columns (swing_time, swing_max_speed, swing_min_time, swing_model), over the
  /// config's `swing` section; stance_* and swing_start_* are in `request`.
  std::optional<double> swing_time, swing_max_speed, swing_min_time;
  std::string swing_model;
};

/// Parses a manifest: CSV with a header line. Columns (any order): cloud, com_x, com_y, com_z,
/// vel_x, vel_y, vel_z (required); name, origin_x, origin_y, origin_z, dir_x, dir_y, config,
/// topic, time, pose_x, pose_y, pose_z, pose_qx, pose_qy, pose_qz, pose_qw, up_x, up_y, up_z,
/// level, fixed_frame, base_frame, com_offset_x, com_offset_y, com_offset_z, odom_topic,
/// push_speed, fuse, stance_x, stance_y, stance_z, swing_start_x, swing_start_y, swing_start_z,
/// swing_time, swing_max_speed, swing_min_time, swing_model (optional; a cell may be empty;
/// level is true/false or 1/0). A row with
/// fixed_frame and base_frame reads the robot's state from its recording (com_* then stay
/// empty, and the columns com_* and vel_* may be absent; vel_* is the push). A recording row
/// names its topic; without a
/// time it becomes one run per message (<name>-msg-NNNN). Relative paths are relative to
/// `base_dir`; `#` lines and blank lines are skipped. @throws Error (usage) naming the line
/// and column.
std::vector<ManifestRow> parseManifest(const std::string& text, const std::string& source,
                                       const std::string& base_dir);

/// The manifest file (base_dir = its directory).
std::vector<ManifestRow> loadManifest(const std::string& path);

struct BatchOptions {
  std::string out;      ///< output directory
  int jobs = 0;         ///< workers; 0 = all cores
  bool resume = false;  ///< skip runs whose outputs are complete
  int shard = 0;        ///< run only rows with index % shards == shard
  int shards = 1;
  bool progress_bar = false;  ///< a live bar (a terminal) instead of one line per run
  bool quiet = false;
  bool no_images = false;  ///< every run writes footholds.json only (report.images: false)
  bool mcap = false;       ///< every run also writes footholds.mcap (docs/INTERFACES.md)
  /// With more than one worker: each worker a process of its own (forked when the batch
  /// starts, before any thread), instead of a thread of this one. A run that crashes its
  /// process then fails alone; the others go on.
  bool processes = false;
};

/// Parses "K/N" with 0 <= K < N. @throws Error (usage).
std::pair<int, int> parseShard(const std::string& text);

struct RunOutcome {
  std::string id;
  std::string status;  ///< "ok", "failed", "resumed" (complete from an earlier batch)
  std::string error;   ///< the error line of a failed run
  int candidates = 0, feasible = 0;
  double ms = 0.0;
  std::optional<double> stamp;          ///< the cloud's header stamp (a recording's message) [s]
  std::optional<perception::Vec3> com;  ///< the state the run used (given, or recorded)
  std::optional<perception::Vec3> vel;
};

struct BatchSummary {
  std::vector<RunOutcome> runs;  ///< this shard's runs, in manifest order
  int ok = 0, failed = 0, resumed = 0;
  double wall_ms = 0.0;
  std::string summary_csv, index_html;  ///< the files written
};

/// Whether dir holds a complete run: footholds.json (written last) parses as
/// footholds.map/1, and both images are present.
bool runIsComplete(const std::string& dir, RunOutcome* outcome = nullptr);

/// Runs the shard's rows on `jobs` workers. Writes summary.csv (run, status, error, feasible,
/// candidates, time_ms) and index.html into opt.out (with a -K-of-N suffix for shards).
/// Progress goes to `progress`.
/// Combines the shards of a batch (DIR/summary-K-of-N.csv, K = 0 .. N-1, written by runBatch
/// with --shard K/N into one DIR) into DIR/summary.csv and DIR/index.html, as the unsharded
/// batch writes them: the rows in manifest order, each from its own shard. @throws Error
/// (input) when a shard is missing, the shards disagree on N, or a row is missing, repeated
/// or not the manifest's.
BatchSummary mergeBatchShards(const std::vector<ManifestRow>& rows, const std::string& dir);

/// A successful run's outcome: status ok, its counts, stamp and state (not its time).
void recordOutcome(const RunResult& r, RunOutcome* o);

/// Writes DIR/summary<suffix>.csv and DIR/index<suffix>.html for the runs of `sum` (each run
/// in DIR/<id>), counting its ok / failed / resumed runs first.
void writeBatchIndex(const std::string& dir, const std::string& suffix, BatchSummary& sum);

BatchSummary runBatch(const std::vector<ManifestRow>& rows, const BatchOptions& opt,
                      std::ostream& progress);

}  // namespace footholds::pipeline
