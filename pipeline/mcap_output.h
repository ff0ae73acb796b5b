// `--mcap FILE` (docs/INTERFACES.md, "MCAP output"): a run's or an atlas's results as a ROS 2
// MCAP file (profile ros2, ros2msg schemas, CDR messages) for Foxglove and RViz: the
// footholds and the terrain as markers, the points the run used, the corridor's elevation or
// the atlas's raster layers as a grid_map, each message stamped with the cloud's stamp when the
// input is a recording.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace footholds::pipeline {

struct RunRequest;
struct RunResult;
struct AtlasRequest;
struct Atlas;

/// The topics.
inline constexpr const char* kMarkersTopic = "/footholds/markers";
inline constexpr const char* kPointsTopic = "/footholds/points";
inline constexpr const char* kMapTopic = "/footholds/map";

class McapOutput {
 public:
  /// Checks that `path` can be written (a file name in an existing folder) before any work.
  /// @throws Error (usage) naming --mcap.
  explicit McapOutput(std::string path);
  /// One held in memory (bytes()), for a batch's run folders.
  McapOutput();
  McapOutput(McapOutput&&) noexcept;
  McapOutput& operator=(McapOutput&&) noexcept;
  ~McapOutput();

  /// A run's messages at the cloud's stamp (0 for a cloud that is not a recording's message).
  void addRun(const RunRequest& request, const RunResult& result);
  /// An atlas's messages.
  void addAtlas(const AtlasRequest& request, const Atlas& atlas);
  /// Writes the file whole (write, then rename). @throws Error (input) when it cannot.
  void write();
  /// The file's bytes (instead of write()); the output is spent afterwards.
  std::string bytes();

  [[nodiscard]] std::uint64_t messages() const;
  [[nodiscard]] const std::string& path() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace footholds::pipeline
