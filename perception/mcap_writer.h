// An MCAP writer (mcap.dev/spec), the mirror of the reader in rosbag2.cpp: the header, the
// data section in chunks (zstd, Debian's libzstd, or uncompressed) each followed by its
// message index records, the data end with the data section's CRC, and the summary (schemas,
// channels, statistics, chunk indexes, summary offsets) that lets a viewer seek at once.
// The file is built in memory and handed over whole: the caller writes it (write, then
// rename). Internal to footholds (not an installed header).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace footholds::perception::mcap {

class Writer {
 public:
  enum class Compression { kNone, kZstd };
  /// @param profile the header's profile ("ros2"); @param library the writing library's name;
  /// @param chunk_size a chunk is closed once its records exceed this many bytes.
  Writer(const std::string& profile, const std::string& library,
         Compression compression = Compression::kZstd, std::size_t chunk_size = 1 << 20);

  /// A schema (id from 1): its name, encoding ("ros2msg") and definition text.
  std::uint16_t addSchema(const std::string& name, const std::string& encoding,
                          const std::string& data);
  /// A channel (id from 0) on a topic with a schema, its messages' encoding ("cdr").
  std::uint16_t addChannel(std::uint16_t schema, const std::string& topic,
                           const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  /// One message [ns since the epoch]; its sequence number counts the channel's messages.
  void addMessage(std::uint16_t channel, std::uint64_t log_time, std::uint64_t publish_time,
                  const std::vector<std::uint8_t>& data);

  [[nodiscard]] std::uint64_t messageCount() const { return message_count_; }

  /// The whole file: closes the last chunk, writes the data end, the summary and the footer.
  /// The writer is spent afterwards.
  std::string finish();

 private:
  struct SchemaRec {
    std::uint16_t id;
    std::string name, encoding, data;
  };
  struct ChannelRec {
    std::uint16_t id, schema;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
    std::uint32_t sequence = 0;
    bool written = false;  ///< its record is in the data section
  };
  struct ChunkIndexRec {
    std::uint64_t start = 0, end = 0, offset = 0, length = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length = 0, compressed = 0, uncompressed = 0;
  };

  static void schemaRecord(std::string& out, const SchemaRec& s);
  static void channelRecord(std::string& out, const ChannelRec& c);
  void closeChunk();

  std::string file_;   ///< the bytes so far
  std::string chunk_;  ///< the open chunk's records, uncompressed
  Compression compression_;
  std::size_t chunk_size_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  /// Per channel of the open chunk: (log time, offset of the message record in the chunk).
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::vector<SchemaRec> schemas_;
  std::vector<ChannelRec> channels_;
  std::vector<bool> schema_written_;
  std::vector<ChunkIndexRec> chunks_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
};

}  // namespace footholds::perception::mcap
