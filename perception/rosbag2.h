// ROS 2 recordings (rosbag2): an MCAP file (.mcap), an SQLite3 file (.db3), or a rosbag2 folder
// (its metadata.yaml names the storage and the files). The MCAP container is read from its
// public specification (mcap.dev/spec): the data section's records, chunks uncompressed, zstd
// or lz4 (Debian's libzstd, liblz4), their CRC checked (zlib); the summary is not needed. The
// SQLite3 storage through Debian's libsqlite3, the folder's metadata with yaml-cpp.
// Messages are indexed when the recording is opened; a message's bytes are read on demand.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace footholds::perception::ros2 {

struct Topic {
  std::string name;
  std::string type;      ///< e.g. "sensor_msgs/msg/PointCloud2"
  std::string encoding;  ///< the messages' serialization, "cdr" for ROS 2
  std::size_t messages = 0;
};

/// Where one message is: its topic (an index into topics()), its log time and its place.
struct Entry {
  std::size_t topic = 0;
  std::uint64_t log_time = 0;  ///< [ns since the epoch]
  std::size_t file = 0;        ///< which file of the recording
  std::uint64_t chunk = 0;     ///< MCAP: chunk + 1 (0: the data section); SQLite: the row id
  std::uint64_t offset = 0, size = 0;
};

class Recording {
 public:
  /// Opens and indexes the recording. @throws Error (input) naming the file and what is wrong:
  /// missing, empty, not MCAP / SQLite3, truncated, a corrupt or unsupported chunk, a folder
  /// without metadata.yaml, an unsupported storage or compression.
  explicit Recording(const std::string& path);
  /// An MCAP file held in memory (tests, fuzzing); `name` is used in errors.
  static Recording fromMcapBytes(std::vector<std::uint8_t> bytes, const std::string& name);
  Recording(Recording&&) noexcept;
  Recording& operator=(Recording&&) noexcept;
  ~Recording();

  [[nodiscard]] const std::string& storage() const;  ///< "mcap" or "db3"
  [[nodiscard]] const std::vector<Topic>& topics() const;
  /// The earliest log time of any message [ns] (0 without messages).
  [[nodiscard]] std::uint64_t startTime() const;
  /// Every message, in log-time order.
  [[nodiscard]] const std::vector<Entry>& entries() const;
  /// The messages of one topic (by name), in log-time order; empty if there is no such topic.
  [[nodiscard]] std::vector<Entry> entries(const std::string& topic) const;
  /// A message's serialized bytes, or only its first `limit` bytes. @throws Error (input): a
  /// corrupt chunk or row.
  [[nodiscard]] std::vector<std::uint8_t> read(const Entry& e,
                                               std::uint64_t limit = UINT64_MAX) const;

  struct Impl;

 private:
  explicit Recording(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace footholds::perception::ros2
