#include "perception/mcap_writer.h"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <limits>

#include "common/error.h"
#include "perception/mcap_format.h"

namespace footholds::perception::mcap {

std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc) {
  return static_cast<std::uint32_t>(crc32_z(crc, static_cast<const Bytef*>(data), n));
}

namespace {

void u16(std::string& o, std::uint64_t v) { appendLe(o, v, 2); }
void u32(std::string& o, std::uint64_t v) { appendLe(o, v, 4); }
void u64(std::string& o, std::uint64_t v) { appendLe(o, v, 8); }
/// A string or byte array with its 4-byte length.
void str(std::string& o, const std::string& s) {
  u32(o, s.size());
  o += s;
}
/// A record: its opcode, its body's length, its body. Returns its size in bytes.
std::uint64_t record(std::string& out, Op op, const std::string& body) {
  out.push_back(static_cast<char>(op));
  u64(out, body.size());
  out += body;
  return kRecordPrefix + body.size();
}

/// The zstd level of the chunks: the fastest, a point cloud's floats gain little more.
constexpr int kZstdLevel = 1;

}  // namespace

Writer::Writer(const std::string& profile, const std::string& library, Compression compression,
               std::size_t chunk_size)
    : compression_(compression), chunk_size_(std::max<std::size_t>(chunk_size, 1)) {
  file_.append(reinterpret_cast<const char*>(kMagic), sizeof kMagic);
  std::string b;
  str(b, profile);
  str(b, library);
  record(file_, kHeader, b);
}

std::uint16_t Writer::addSchema(const std::string& name, const std::string& encoding,
                                const std::string& data) {
  if (schemas_.size() >= std::numeric_limits<std::uint16_t>::max() - 1)
    throw Error(ErrorKind::kInternal, "MCAP: too many schemas");
  schemas_.push_back({static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data});
  schema_written_.push_back(false);
  return schemas_.back().id;
}

std::uint16_t Writer::addChannel(std::uint16_t schema, const std::string& topic,
                                 const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  if (schema == 0 || schema > schemas_.size())
    throw Error(ErrorKind::kInternal, "MCAP: a channel on an unknown schema");
  if (channels_.size() >= std::numeric_limits<std::uint16_t>::max())
    throw Error(ErrorKind::kInternal, "MCAP: too many channels");
  ChannelRec c;
  c.id = static_cast<std::uint16_t>(channels_.size());
  c.schema = schema;
  c.topic = topic;
  c.encoding = message_encoding;
  c.metadata = metadata;
  channels_.push_back(c);
  return c.id;
}

void Writer::schemaRecord(std::string& out, const SchemaRec& s) {
  std::string b;
  u16(b, s.id);
  str(b, s.name);
  str(b, s.encoding);
  str(b, s.data);
  record(out, kSchema, b);
}

void Writer::channelRecord(std::string& out, const ChannelRec& c) {
  std::string b, m;
  u16(b, c.id);
  u16(b, c.schema);
  str(b, c.topic);
  str(b, c.encoding);
  for (const auto& [k, v] : c.metadata) {
    str(m, k);
    str(m, v);
  }
  str(b, m);
  record(out, kChannel, b);
}

void Writer::addMessage(std::uint16_t channel, std::uint64_t log_time, std::uint64_t publish_time,
                        const std::vector<std::uint8_t>& data) {
  if (channel >= channels_.size())
    throw Error(ErrorKind::kInternal, "MCAP: a message on an unknown channel");
  ChannelRec& c = channels_[channel];
  // A channel's schema and channel records precede its first message, in its chunk.
  if (!c.written) {
    if (!schema_written_[c.schema - 1]) {
      schemaRecord(chunk_, schemas_[c.schema - 1]);
      schema_written_[c.schema - 1] = true;
    }
    channelRecord(chunk_, c);
    c.written = true;
  }
  if (chunk_index_.empty()) {
    chunk_start_ = chunk_end_ = log_time;
  } else {
    chunk_start_ = std::min(chunk_start_, log_time);
    chunk_end_ = std::max(chunk_end_, log_time);
  }
  chunk_index_[channel].emplace_back(log_time, chunk_.size());
  std::string b;
  u16(b, channel);
  u32(b, c.sequence++);
  u64(b, log_time);
  u64(b, publish_time);
  b.append(reinterpret_cast<const char*>(data.data()), data.size());
  record(chunk_, kMessage, b);
  first_time_ = message_count_ == 0 ? log_time : std::min(first_time_, log_time);
  last_time_ = message_count_ == 0 ? log_time : std::max(last_time_, log_time);
  ++message_count_;
  ++channel_counts_[channel];
  if (chunk_.size() >= chunk_size_) closeChunk();
}

void Writer::closeChunk() {
  if (chunk_.empty()) return;
  ChunkIndexRec ix;
  ix.start = chunk_start_;
  ix.end = chunk_end_;
  ix.offset = file_.size();
  ix.uncompressed = chunk_.size();
  std::string compressed;
  const char* name = "";
  if (compression_ == Compression::kZstd) {
    compressed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(),
                                        chunk_.size(), kZstdLevel);
    if (ZSTD_isError(n))
      throw Error(ErrorKind::kInternal, std::string("MCAP: zstd: ") + ZSTD_getErrorName(n));
    compressed.resize(n);
    name = "zstd";
  }
  const std::string& payload = compression_ == Compression::kZstd ? compressed : chunk_;
  ix.compressed = payload.size();
  std::string b;
  u64(b, chunk_start_);
  u64(b, chunk_end_);
  u64(b, chunk_.size());
  u32(b, crc32(chunk_.data(), chunk_.size()));
  str(b, name);
  u64(b, payload.size());
  b += payload;
  ix.length = record(file_, kChunk, b);
  // Its message index records, one per channel, right after it.
  const std::uint64_t index_start = file_.size();
  for (const auto& [channel, entries] : chunk_index_) {
    ix.index_offsets[channel] = file_.size();
    std::string m, e;
    u16(m, channel);
    for (const auto& [t, off] : entries) {
      u64(e, t);
      u64(e, off);
    }
    str(m, e);
    record(file_, kMessageIndex, m);
  }
  ix.index_length = file_.size() - index_start;
  chunks_.push_back(std::move(ix));
  chunk_.clear();
  chunk_index_.clear();
}

std::string Writer::finish() {
  closeChunk();
  {
    std::string b;
    u32(b, crc32(file_.data(), file_.size()));
    record(file_, kDataEnd, b);
  }
  const std::uint64_t summary_start = file_.size();
  // Each group of the summary and where it lies, for the summary offsets.
  std::vector<std::pair<Op, std::pair<std::uint64_t, std::uint64_t>>> groups;
  const auto group = [&](Op op, std::uint64_t start) {
    if (file_.size() > start) groups.push_back({op, {start, file_.size() - start}});
  };
  std::uint64_t at = file_.size();
  for (const SchemaRec& s : schemas_) schemaRecord(file_, s);
  group(kSchema, at);
  at = file_.size();
  for (const ChannelRec& c : channels_) channelRecord(file_, c);
  group(kChannel, at);
  at = file_.size();
  {
    std::string b, m;
    u64(b, message_count_);
    u16(b, schemas_.size());
    u32(b, channels_.size());
    u32(b, 0);  // attachments
    u32(b, 0);  // metadata
    u32(b, chunks_.size());
    u64(b, first_time_);
    u64(b, last_time_);
    for (const auto& [channel, n] : channel_counts_) {
      u16(m, channel);
      u64(m, n);
    }
    str(b, m);
    record(file_, kStatistics, b);
  }
  group(kStatistics, at);
  at = file_.size();
  for (const ChunkIndexRec& ix : chunks_) {
    std::string b, m;
    u64(b, ix.start);
    u64(b, ix.end);
    u64(b, ix.offset);
    u64(b, ix.length);
    for (const auto& [channel, off] : ix.index_offsets) {
      u16(m, channel);
      u64(m, off);
    }
    str(b, m);
    u64(b, ix.index_length);
    str(b, compression_ == Compression::kZstd ? "zstd" : "");
    u64(b, ix.compressed);
    u64(b, ix.uncompressed);
    record(file_, kChunkIndex, b);
  }
  group(kChunkIndex, at);
  const std::uint64_t offsets_start = file_.size();
  for (const auto& [op, span] : groups) {
    std::string b;
    b.push_back(static_cast<char>(op));
    u64(b, span.first);
    u64(b, span.second);
    record(file_, kSummaryOffset, b);
  }
  // The footer; its CRC covers the summary up to and including summary_offset_start.
  file_.push_back(static_cast<char>(kFooter));
  u64(file_, 8 + 8 + 4);
  u64(file_, summary_start);
  u64(file_, offsets_start);
  u32(file_, crc32(file_.data() + summary_start, file_.size() - summary_start));
  file_.append(reinterpret_cast<const char*>(kMagic), sizeof kMagic);
  std::string out;
  out.swap(file_);
  return out;
}

}  // namespace footholds::perception::mcap
