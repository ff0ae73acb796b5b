// The MCAP container's fixed parts (mcap.dev/spec), shared by the reader (rosbag2.cpp) and the
// writer (mcap_writer.cpp): the magic, the record opcodes, little-endian fields and the CRC-32
// the format checks (zlib's). Internal to footholds (not an installed header).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace footholds::perception::mcap {

/// The 8 bytes that open and close every MCAP file.
inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

/// Record opcodes.
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// A record's opcode and length prefix [bytes].
inline constexpr std::size_t kRecordPrefix = 9;

/// A little-endian unsigned field of `bytes` bytes at p.
inline std::uint64_t readLe(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int b = 0; b < bytes; ++b) v |= static_cast<std::uint64_t>(p[b]) << (8 * b);
  return v;
}

/// Appends a little-endian unsigned field of `bytes` bytes.
inline void appendLe(std::string& out, std::uint64_t v, int bytes) {
  for (int b = 0; b < bytes; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xFF));
}

/// CRC-32 (ISO-HDLC, as zlib computes it) of n bytes, continuing from `crc` (0 to start).
std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0);

}  // namespace footholds::perception::mcap
