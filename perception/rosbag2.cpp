#include "perception/rosbag2.h"

#include <fcntl.h>
#include <lz4frame.h>
#include <sqlite3.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>
#include <zstd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include "common/error.h"
#include "common/percent.h"
#include "common/recording.h"
#include "perception/mcap_format.h"

namespace footholds::perception::ros2 {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw Error(ErrorKind::kInput, "cannot load '" + path + "': " + what);
}

/// One file of a recording.
class Source {
 public:
  virtual ~Source() = default;
  /// Its topics (name, type, encoding; counts are filled by the recording) and its messages,
  /// whose `topic` indexes the returned topics.
  virtual void index(std::vector<Topic>& topics, std::vector<Entry>& entries) = 0;
  /// The message's first `limit` bytes (all of them by default).
  virtual std::vector<std::uint8_t> read(const Entry& e, std::uint64_t limit) = 0;
};

// ---- MCAP ----

using mcap::kMagic;
/// Chunks larger than this when uncompressed are refused (a corrupt size, not a recording).
constexpr std::uint64_t kMaxChunk = std::uint64_t{1} << 32;
/// ... and so are chunks that would inflate by more than this (beyond their first MiB).
constexpr std::uint64_t kMaxRatio = 1000;

/// A little-endian field reader over one record's body.
class Fields {
 public:
  Fields(const std::uint8_t* p, std::uint64_t n, const std::string& path, std::uint64_t at)
      : p_(p), n_(n), path_(path), at_(at) {}
  std::uint16_t u16() { return static_cast<std::uint16_t>(num(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(num(4)); }
  std::uint64_t u64() { return num(8); }
  std::string str() {
    const std::uint32_t k = u32();
    const std::uint8_t* s = take(k);
    return std::string(reinterpret_cast<const char*>(s), k);
  }
  const std::uint8_t* take(std::uint64_t k) {
    if (k > n_ - i_)
      bad(path_, "corrupt MCAP record at byte " + std::to_string(at_) + ": a field runs past its " +
                     std::to_string(n_) + " bytes");
    const std::uint8_t* q = p_ + i_;
    i_ += k;
    return q;
  }
  [[nodiscard]] std::uint64_t left() const { return n_ - i_; }
  [[nodiscard]] std::uint64_t pos() const { return i_; }

 private:
  std::uint64_t num(int k) { return mcap::readLe(take(static_cast<std::uint64_t>(k)), k); }
  const std::uint8_t* p_;
  std::uint64_t n_, i_ = 0;
  const std::string& path_;
  std::uint64_t at_;
};

/// The bytes of an MCAP file: mapped from disk, or held in memory.
struct Bytes {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  void* map = nullptr;
  std::vector<std::uint8_t> owned;
  Bytes() = default;
  Bytes(const Bytes&) = delete;
  Bytes& operator=(const Bytes&) = delete;
  ~Bytes() {
    if (map) munmap(map, size);
  }
};

class McapSource final : public Source {
 public:
  McapSource(std::string path, std::unique_ptr<Bytes> bytes)
      : path_(std::move(path)), b_(std::move(bytes)) {}

  static std::unique_ptr<McapSource> open(const std::string& path) {
    auto b = std::make_unique<Bytes>();
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) bad(path, std::strerror(errno));
    struct stat st {};
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      bad(path, "not a regular file");
    }
    b->size = static_cast<std::size_t>(st.st_size);
    if (b->size > 0) {
      b->map = mmap(nullptr, b->size, PROT_READ, MAP_PRIVATE, fd, 0);
      ::close(fd);
      if (b->map == MAP_FAILED) {
        b->map = nullptr;
        bad(path, std::string("cannot map the file: ") + std::strerror(errno));
      }
      b->data = static_cast<const std::uint8_t*>(b->map);
    } else {
      ::close(fd);
    }
    return std::make_unique<McapSource>(path, std::move(b));
  }

  void index(std::vector<Topic>& topics, std::vector<Entry>& entries) override {
    if (b_->size == 0) bad(path_, "the file is empty (0 bytes)");
    if (b_->size < 8 || std::memcmp(b_->data, kMagic, 8) != 0)
      bad(path_, "not an MCAP file (its first bytes are not the MCAP magic)");
    topics_ = &topics;
    entries_ = &entries;
    std::uint64_t pos = 8;
    bool header = false;
    while (pos < b_->size) {
      if (b_->size - pos < 9) {
        if (b_->size - pos == 8 && std::memcmp(b_->data + pos, kMagic, 8) == 0) break;
        bad(path_, "truncated: " + std::to_string(b_->size - pos) + " stray bytes at the end");
      }
      const std::uint8_t op = b_->data[pos];
      const std::uint64_t len = mcap::readLe(b_->data + pos + 1, 8);
      if (len > b_->size - pos - 9)
        bad(path_, "truncated: the record at byte " + std::to_string(pos) + " claims " +
                       std::to_string(len) + " bytes, the file has " +
                       std::to_string(b_->size - pos - 9) + " more");
      if (!header && op != mcap::kHeader) bad(path_, "not an MCAP file (no header record)");
      header = true;
      Fields f(b_->data + pos + 9, len, path_, pos);
      if (op == mcap::kFooter || op == mcap::kDataEnd)
        break;  // the footer, or the data section's end
      if (op == mcap::kChunk) {
        chunk(f, pos);
      } else {
        record(op, f, 0, pos + 9);
      }
      pos += 9 + len;
    }
    if (!header) bad(path_, "not an MCAP file (no header record)");
  }

  std::vector<std::uint8_t> read(const Entry& e, std::uint64_t limit) override {
    const std::uint8_t* base = b_->data;
    std::uint64_t size = b_->size;
    const std::lock_guard<std::mutex> lock(mutex_);
    if (e.chunk > 0) {
      if (cached_ != e.chunk) {
        cache_ = decompress(chunks_.at(e.chunk - 1));
        cached_ = e.chunk;
      }
      base = cache_.data();
      size = cache_.size();
    }
    if (e.offset > size || e.size > size - e.offset) bad(path_, "a message lies outside its chunk");
    return {base + e.offset, base + e.offset + std::min(e.size, limit)};
  }

 private:
  struct Chunk {
    std::uint64_t at = 0;  ///< the record's offset in the file (for errors)
    const std::uint8_t* data = nullptr;
    std::uint64_t size = 0, usize = 0;
    std::uint32_t crc = 0;
    std::string compression;
  };
  struct Channel {
    std::size_t topic = 0;
  };

  void chunk(Fields& f, std::uint64_t at) {
    Chunk c;
    c.at = at;
    f.u64();  // message start time
    f.u64();  // message end time
    c.usize = f.u64();
    c.crc = f.u32();
    c.compression = f.str();
    c.size = f.u64();
    c.data = f.take(c.size);
    if (c.compression != "" && c.compression != "zstd" && c.compression != "lz4")
      bad(path_, "the chunk at byte " + std::to_string(at) + " has an unsupported compression '" +
                     c.compression.substr(0, 32) + "' (expected zstd, lz4 or none)");
    if (c.usize > kMaxChunk)
      bad(path_, "the chunk at byte " + std::to_string(at) + " claims " + std::to_string(c.usize) +
                     " bytes uncompressed");
    // A decompression bomb (gigabytes of zeros in kilobytes) is refused before it is inflated:
    // no recorded message compresses by more than kMaxRatio.
    if (!c.compression.empty() && c.usize > kMaxRatio * c.size + (std::uint64_t{1} << 20))
      bad(path_, "the chunk at byte " + std::to_string(at) + " claims " + std::to_string(c.usize) +
                     " bytes uncompressed from " + std::to_string(c.size) +
                     " (more than 1000 to 1: a decompression bomb, not a recording)");
    chunks_.push_back(c);
    const std::vector<std::uint8_t> records = decompress(chunks_.back());
    const std::uint64_t id = chunks_.size();
    std::uint64_t pos = 0;
    while (pos < records.size()) {
      if (records.size() - pos < 9)
        bad(path_, "the chunk at byte " + std::to_string(at) + " ends inside a record");
      const std::uint8_t op = records[pos];
      const std::uint64_t len = mcap::readLe(records.data() + pos + 1, 8);
      if (len > records.size() - pos - 9)
        bad(path_,
            "the chunk at byte " + std::to_string(at) + " holds a record running past its end");
      Fields g(records.data() + pos + 9, len, path_, at);
      record(op, g, id, pos + 9);
      pos += 9 + len;
    }
  }

  /// A schema, channel or message record (others are skipped). `chunk` and `body` place a
  /// message's bytes: the chunk (0: the file) and the record body's offset in it.
  void record(std::uint8_t op, Fields& f, std::uint64_t chunk, std::uint64_t body) {
    if (op == mcap::kSchema) {
      const std::uint16_t id = f.u16();
      const std::string name = f.str();
      if (id != 0) schemas_[id] = name;
    } else if (op == mcap::kChannel) {
      const std::uint16_t id = f.u16();
      const std::uint16_t schema = f.u16();
      const std::string topic = f.str();
      const std::string encoding = f.str();
      if (channels_.count(id)) return;  // a repeated channel
      const auto s = schemas_.find(schema);
      const std::string type = s == schemas_.end() ? "" : s->second;
      std::size_t t = 0;
      while (t < topics_->size() && (*topics_)[t].name != topic) ++t;
      if (t == topics_->size()) topics_->push_back({topic, type, encoding, 0});
      channels_[id] = {t};
    } else if (op == mcap::kMessage) {
      const std::uint16_t channel = f.u16();
      f.u32();  // sequence
      const std::uint64_t log_time = f.u64();
      f.u64();  // publish time
      const auto c = channels_.find(channel);
      if (c == channels_.end())
        bad(path_, "a message on channel " + std::to_string(channel) +
                       ", which no channel record defines before it");
      Entry e;
      e.topic = c->second.topic;
      e.log_time = log_time;
      e.chunk = chunk;
      e.offset = body + f.pos();
      e.size = f.left();
      entries_->push_back(e);
    }
  }

  std::vector<std::uint8_t> decompress(const Chunk& c) const {
    const std::string where = "the chunk at byte " + std::to_string(c.at);
    std::vector<std::uint8_t> out;
    if (c.compression.empty()) {
      out.assign(c.data, c.data + c.size);
    } else if (c.compression == "zstd") {
      std::unique_ptr<ZSTD_DStream, decltype(&ZSTD_freeDStream)> z(ZSTD_createDStream(),
                                                                   &ZSTD_freeDStream);
      // Room for one byte more than declared: a chunk that holds more is corrupt.
      const std::uint64_t cap = c.usize + 1;
      out.resize(std::min<std::uint64_t>(cap, 1 << 20));
      ZSTD_inBuffer in{c.data, c.size, 0};
      ZSTD_outBuffer o{out.data(), out.size(), 0};
      while (true) {
        const std::size_t in0 = in.pos, out0 = o.pos;
        const std::size_t r = ZSTD_decompressStream(z.get(), &o, &in);
        if (ZSTD_isError(r))
          bad(path_, where + ": corrupt zstd data (" + ZSTD_getErrorName(r) + ")");
        if (r == 0 && in.pos == in.size) break;
        if (o.pos == o.size) {
          if (out.size() >= cap) bad(path_, where + ": more data than its declared size");
          out.resize(std::min<std::uint64_t>(cap, 2 * out.size()));
          o = {out.data(), out.size(), o.pos};
        } else if (in.pos == in.size || (in.pos == in0 && o.pos == out0)) {
          bad(path_, where + ": truncated zstd data");
        }
      }
      out.resize(o.pos);
    } else {  // lz4 frames
      LZ4F_dctx* ctx = nullptr;
      if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
        bad(path_, "cannot create an lz4 context");
      std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> guard(
          ctx, &LZ4F_freeDecompressionContext);
      const std::uint64_t cap = c.usize + 1;
      out.resize(std::min<std::uint64_t>(cap, 1 << 20));
      std::size_t in_pos = 0, out_pos = 0;
      while (true) {
        std::size_t in_n = c.size - in_pos, out_n = out.size() - out_pos;
        const std::size_t r =
            LZ4F_decompress(ctx, out.data() + out_pos, &out_n, c.data + in_pos, &in_n, nullptr);
        if (LZ4F_isError(r))
          bad(path_, where + ": corrupt lz4 data (" + LZ4F_getErrorName(r) + ")");
        in_pos += in_n;
        out_pos += out_n;
        if (r == 0 && in_pos == c.size) break;
        if (r == 0) continue;  // another frame follows
        if (out_pos == out.size()) {
          if (out.size() >= cap) bad(path_, where + ": more data than its declared size");
          out.resize(std::min<std::uint64_t>(cap, 2 * out.size()));
        } else if (in_pos == c.size || (in_n == 0 && out_n == 0)) {
          bad(path_, where + ": truncated lz4 data");
        }
      }
      out.resize(out_pos);
    }
    if (out.size() != c.usize)
      bad(path_, where + ": " + std::to_string(out.size()) + " bytes uncompressed, declared " +
                     std::to_string(c.usize));
    if (c.crc != 0) {
      if (mcap::crc32(out.data(), out.size()) != c.crc)
        bad(path_, where + ": CRC mismatch (corrupt)");
    }
    return out;
  }

  std::string path_;
  std::unique_ptr<Bytes> b_;
  std::vector<Chunk> chunks_;
  std::map<std::uint16_t, std::string> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<Topic>* topics_ = nullptr;
  std::vector<Entry>* entries_ = nullptr;
  std::mutex mutex_;
  std::uint64_t cached_ = 0;
  std::vector<std::uint8_t> cache_;
};

/// The largest metadata.yaml read [bytes] (a recording's lists its files and topics).
constexpr std::uintmax_t kMaxMetadataBytes = std::uintmax_t{4} << 20;

// ---- SQLite3 ----

class Db3Source final : public Source {
 public:
  explicit Db3Source(std::string path) : path_(std::move(path)) {
    std::error_code ec;
    if (!fs::is_regular_file(path_, ec)) bad(path_, "no such file");
    if (fs::file_size(path_, ec) == 0) bad(path_, "the file is empty (0 bytes)");
    // Read only, and immutable unless a write-ahead log lies beside it (a recording still being
    // written, or not checkpointed): SQLite then neither locks nor creates the -shm / -wal files
    // next to the input, and a recording on read-only media opens.
    const bool wal = fs::exists(path_ + "-wal", ec);
    const std::string uri = "file:" + percentEncode(fs::absolute(path_, ec).string(), "/") +
                            (wal ? "?mode=ro" : "?mode=ro&immutable=1");
    if (sqlite3_open_v2(uri.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) !=
        SQLITE_OK) {
      const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      bad(path_, "not a readable SQLite3 file (" + msg + ")");
    }
    // Every query ends within a time bound (checked every 10,000 virtual machine steps).
    sqlite3_progress_handler(
        db_, 10000,
        [](void* self) {
          auto* me = static_cast<Db3Source*>(self);
          return std::chrono::steady_clock::now() > me->deadline_ ? 1 : 0;
        },
        this);
  }
  ~Db3Source() override { sqlite3_close(db_); }
  Db3Source(const Db3Source&) = delete;
  Db3Source& operator=(const Db3Source&) = delete;

  void index(std::vector<Topic>& topics, std::vector<Entry>& entries) override {
    // Only the rosbag2 schema's tables are read: a view (a recursive one never ends) is no
    // recording's.
    int tables = 0;
    query("SELECT name FROM sqlite_master WHERE type = 'table' AND name IN ('topics', 'messages')",
          [&](sqlite3_stmt*) { ++tables; });
    if (tables != 2)
      bad(path_, "not a rosbag2 SQLite3 file (its topics and messages are not both tables)");
    std::map<std::int64_t, std::size_t> ids;
    query("SELECT id, name, type, serialization_format FROM topics", [&](sqlite3_stmt* s) {
      const std::string name = text(s, 1);
      std::size_t t = 0;
      while (t < topics.size() && topics[t].name != name) ++t;
      if (t == topics.size()) topics.push_back({name, text(s, 2), text(s, 3), 0});
      ids[sqlite3_column_int64(s, 0)] = t;
    });
    query("SELECT id, topic_id, timestamp, length(data) FROM messages ORDER BY timestamp, id",
          [&](sqlite3_stmt* s) {
            const auto t = ids.find(sqlite3_column_int64(s, 1));
            if (t == ids.end())
              bad(path_, "message " + std::to_string(sqlite3_column_int64(s, 0)) +
                             " names topic id " + std::to_string(sqlite3_column_int64(s, 1)) +
                             ", which the topics table does not hold");
            Entry e;
            e.topic = t->second;
            e.log_time =
                static_cast<std::uint64_t>(std::max<sqlite3_int64>(0, sqlite3_column_int64(s, 2)));
            e.chunk = static_cast<std::uint64_t>(sqlite3_column_int64(s, 0));
            e.size = static_cast<std::uint64_t>(sqlite3_column_int64(s, 3));
            entries.push_back(e);
          });
  }

  std::vector<std::uint8_t> read(const Entry& e, std::uint64_t limit) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::uint8_t> out;
    bool found = false;
    const std::string data =
        limit >= e.size ? "data" : "substr(data, 1, " + std::to_string(limit) + ")";
    query("SELECT " + data + " FROM messages WHERE id = " + std::to_string(e.chunk),
          [&](sqlite3_stmt* s) {
            const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(s, 0));
            const int n = sqlite3_column_bytes(s, 0);
            if (p && n > 0) out.assign(p, p + n);
            found = true;
          });
    if (!found) bad(path_, "message row " + std::to_string(e.chunk) + " is gone");
    return out;
  }

 private:
  static std::string text(sqlite3_stmt* s, int col) {
    const unsigned char* t = sqlite3_column_text(s, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  template <typename Fn>
  void query(const std::string& sql, Fn&& row) {
    deadline_ = std::chrono::steady_clock::now() + std::chrono::seconds(kQuerySeconds);
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK)
      bad(path_, std::string("not a rosbag2 SQLite3 file (") + sqlite3_errmsg(db_) + ")");
    std::unique_ptr<sqlite3_stmt, decltype(&sqlite3_finalize)> guard(s, &sqlite3_finalize);
    int rc;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) row(s);
    if (rc == SQLITE_INTERRUPT)
      bad(path_, "a query of the recording took over " + std::to_string(kQuerySeconds) +
                     " s (not a rosbag2 SQLite3 file as recorded)");
    if (rc != SQLITE_DONE)
      bad(path_, std::string("corrupt SQLite3 file (") + sqlite3_errmsg(db_) + ")");
  }

  static constexpr int kQuerySeconds = 120;
  std::string path_;
  sqlite3* db_ = nullptr;
  std::chrono::steady_clock::time_point deadline_ = std::chrono::steady_clock::now();
  std::mutex mutex_;
};

std::unique_ptr<Source> openFile(const std::string& path, const std::string& storage) {
  if (storage == "mcap") return McapSource::open(path);
  return std::make_unique<Db3Source>(path);
}

}  // namespace

struct Recording::Impl {
  std::string storage;
  std::vector<std::unique_ptr<Source>> files;
  std::vector<Topic> topics;
  std::vector<Entry> entries;

  /// Indexes the files, merging their topics by name, and sorts every message by time.
  void build() {
    for (std::size_t f = 0; f < files.size(); ++f) {
      std::vector<Topic> local;
      std::vector<Entry> es;
      files[f]->index(local, es);
      std::vector<std::size_t> map(local.size());
      for (std::size_t t = 0; t < local.size(); ++t) {
        std::size_t g = 0;
        while (g < topics.size() && topics[g].name != local[t].name) ++g;
        if (g == topics.size()) topics.push_back(local[t]);
        map[t] = g;
      }
      for (Entry& e : es) {
        e.topic = map[e.topic];
        e.file = f;
        entries.push_back(e);
      }
    }
    std::stable_sort(entries.begin(), entries.end(),
                     [](const Entry& a, const Entry& b) { return a.log_time < b.log_time; });
    for (const Entry& e : entries) ++topics[e.topic].messages;
  }
};

Recording::Recording(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Recording::Recording(Recording&&) noexcept = default;
Recording& Recording::operator=(Recording&&) noexcept = default;
Recording::~Recording() = default;

Recording::Recording(const std::string& path) : impl_(std::make_unique<Impl>()) {
  std::error_code ec;
  fs::path dir;
  if (fs::is_directory(path, ec)) dir = path;
  if (fs::path(path).filename() == "metadata.yaml") dir = fs::path(path).parent_path();
  if (dir.empty()) {
    if (!fs::exists(path, ec)) bad(path, "no such file");
    impl_->storage = lowerExtension(path) == ".db3" ? "db3" : "mcap";
    impl_->files.push_back(openFile(path, impl_->storage));
  } else {
    const fs::path meta = dir / "metadata.yaml";
    if (!fs::exists(meta, ec))
      bad(path, "a folder without metadata.yaml (not a rosbag2 recording)");
    // A regular file of bounded size (a FIFO would block the open, a huge file the parser).
    if (!fs::is_regular_file(meta, ec)) bad(meta.string(), "is not a regular file");
    const auto size = fs::file_size(meta, ec);
    if (ec || size > kMaxMetadataBytes)
      bad(meta.string(), "is larger than " + std::to_string(kMaxMetadataBytes >> 20) +
                             " MiB: no rosbag2 metadata is");
    YAML::Node info;
    try {
      std::ifstream in(meta, std::ios::binary);
      std::string text(static_cast<std::size_t>(size), '\0');
      in.read(text.data(), static_cast<std::streamsize>(size));
      if (in.gcount() != static_cast<std::streamsize>(size)) bad(meta.string(), "cannot be read");
      info = YAML::Load(text)["rosbag2_bagfile_information"];
    } catch (const YAML::Exception& e) {
      bad(meta.string(), std::string("malformed YAML: ") + e.what());
    }
    if (!info || !info.IsMap()) bad(meta.string(), "no rosbag2_bagfile_information");
    try {
      const std::string storage =
          info["storage_identifier"] ? info["storage_identifier"].as<std::string>() : "sqlite3";
      if (storage != "sqlite3" && storage != "mcap")
        bad(meta.string(), "unsupported storage '" + storage + "' (expected sqlite3 or mcap)");
      const std::string mode =
          info["compression_mode"] ? info["compression_mode"].as<std::string>() : "";
      if (!mode.empty() && lowerCase(mode) != "none")
        bad(meta.string(), "rosbag2 compression (compression_mode: " + mode +
                               ") is not supported: decompress the recording first "
                               "(ros2 bag convert)");
      impl_->storage = storage == "mcap" ? "mcap" : "db3";
      const YAML::Node files = info["relative_file_paths"];
      if (!files || !files.IsSequence() || files.size() == 0)
        bad(meta.string(), "relative_file_paths names no file");
      for (const YAML::Node& f : files) {
        const fs::path p = dir / f.as<std::string>();
        if (!fs::exists(p, ec)) bad(meta.string(), "its file '" + p.string() + "' is missing");
        impl_->files.push_back(openFile(p.string(), storage == "mcap" ? "mcap" : "db3"));
      }
    } catch (const YAML::Exception& e) {
      bad(meta.string(), std::string("malformed metadata: ") + e.what());
    }
  }
  impl_->build();
}

Recording Recording::fromMcapBytes(std::vector<std::uint8_t> bytes, const std::string& name) {
  auto b = std::make_unique<Bytes>();
  b->owned = std::move(bytes);
  b->data = b->owned.data();
  b->size = b->owned.size();
  auto impl = std::make_unique<Impl>();
  impl->storage = "mcap";
  impl->files.push_back(std::make_unique<McapSource>(name, std::move(b)));
  impl->build();
  return Recording(std::move(impl));
}

const std::string& Recording::storage() const { return impl_->storage; }
const std::vector<Topic>& Recording::topics() const { return impl_->topics; }
std::uint64_t Recording::startTime() const {
  return impl_->entries.empty() ? 0 : impl_->entries.front().log_time;
}
const std::vector<Entry>& Recording::entries() const { return impl_->entries; }

std::vector<Entry> Recording::entries(const std::string& topic) const {
  std::vector<Entry> out;
  for (const Entry& e : impl_->entries)
    if (impl_->topics[e.topic].name == topic) out.push_back(e);
  return out;
}

std::vector<std::uint8_t> Recording::read(const Entry& e, std::uint64_t limit) const {
  return impl_->files.at(e.file)->read(e, limit);
}

}  // namespace footholds::perception::ros2
