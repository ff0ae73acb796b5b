#include "pipeline/batch.h"

#include <poll.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <thread>

#include "common/error.h"
#include "common/percent.h"
#include "common/recording.h"
#include "perception/atomic_file.h"
#include "pipeline/files.h"
#include "pipeline/mcap_output.h"
#include "pipeline/report.h"

namespace footholds::pipeline {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Splits one CSV line: commas separate fields, double quotes protect commas ("" is a quote).
std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  for (std::string& f : out) {
    const auto b = f.find_first_not_of(" \t"), e = f.find_last_not_of(" \t");
    f = b == std::string::npos ? "" : f.substr(b, e - b + 1);
  }
  return out;
}

/// A text cell a spreadsheet would run as a formula (it starts with =, +, -, @, a tab or a
/// carriage return) gets a leading apostrophe: shown as text.
std::string notFormula(const std::string& s) {
  if (!s.empty() && std::string("=+-@\t\r").find(s.front()) != std::string::npos) return "'" + s;
  return s;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += (c == '"') ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return q + "\"";
}

std::string html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

/// An SVG plot of feasible footholds over time, for the runs with a stamp (a recording's
/// messages): one point per run that went through (failed runs are in the table). Empty
/// without stamps.
std::string timePlot(const std::vector<RunOutcome>& runs) {
  double t0 = INFINITY, t1 = -INFINITY;
  int top = 1;
  for (const RunOutcome& o : runs)
    if (o.stamp) {
      t0 = std::min(t0, *o.stamp);
      t1 = std::max(t1, *o.stamp);
      top = std::max(top, o.feasible);
    }
  if (!(t1 >= t0)) return "";
  const double W = 720, H = 220, L = 50, R = 20, T = 20, B = 40;
  const double span = t1 > t0 ? t1 - t0 : 1.0;
  auto x = [&](double t) { return L + (W - L - R) * (t - t0) / span; };
  auto y = [&](int f) { return H - B - (H - T - B) * f / static_cast<double>(top); };
  std::ostringstream s;
  char b[160];
  s << "<h2>Feasible footholds over time</h2>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\""
    << W << "\" height=\"" << H << "\" style=\"border:1px solid #ccc\">\n";
  std::snprintf(b, sizeof b, "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"#000\"/>", L,
                H - B, W - R, H - B);
  s << b << '\n';
  std::snprintf(b, sizeof b, "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"#000\"/>", L,
                T, L, H - B);
  s << b << '\n';
  std::snprintf(b, sizeof b, "<text x=\"%g\" y=\"%g\" font-size=\"12\">%d</text>", 8.0, T + 4, top);
  s << b << '\n';
  std::snprintf(b, sizeof b,
                "<text x=\"%g\" y=\"%g\" font-size=\"12\">time since the first message [s], 0 .. "
                "%.3f</text>",
                L, H - 10, t1 - t0);
  s << b << '\n';
  std::string path;
  for (const RunOutcome& o : runs) {
    if (!o.stamp) continue;
    std::snprintf(b, sizeof b, "%s%g,%g", path.empty() ? "M" : " L", x(*o.stamp), y(o.feasible));
    path += b;
    std::snprintf(
        b, sizeof b,
        "<circle cx=\"%g\" cy=\"%g\" r=\"3\" fill=\"#c00\"><title>%s: %d</title></circle>",
        x(*o.stamp), y(o.feasible), html(o.id).substr(0, 60).c_str(), o.feasible);
    s << b << '\n';
  }
  if (!path.empty()) s << "<path d=\"" << path << "\" fill=\"none\" stroke=\"#c00\"/>\n";
  s << "</svg>\n";
  return s.str();
}

/// Runs one row into out/id; never throws (the error is the outcome).
/// A run's record of its inputs, beside its outputs: the manifest row as written, and the size
/// and modification time of its cloud and its configuration.
constexpr const char* kInputsFile = ".footholds-inputs";

std::string inputsStamp(const ManifestRow& row) {
  std::string out = "row " + row.id + " " + row.signature + "\n";
  for (const std::string& path : {row.request.cloud, row.config}) {
    if (path.empty()) continue;
    struct stat st {};
    out += "file " + path + " ";
    if (::stat(path.c_str(), &st) == 0)
      out += std::to_string(st.st_size) + " " + std::to_string(st.st_mtim.tv_sec) + "." +
             std::to_string(st.st_mtim.tv_nsec);
    out += "\n";
  }
  return out;
}

/// Whether the run in `dir` was made from this row's inputs as they are now.
bool inputsUnchanged(const ManifestRow& row, const std::string& dir) {
  try {
    return readFile(dir + "/" + kInputsFile, 1 << 20) == inputsStamp(row);
  } catch (const Error&) {
    return false;
  }
}

// ---- Worker processes and signals ----

/// The batch's worker processes, for the signal handler (async-signal-safe: a fixed array).
constexpr int kMaxWorkers = 256;
std::atomic<pid_t> g_workers[kMaxWorkers];
std::atomic<int> g_worker_count{0};

void trackWorker(pid_t pid) {
  const int i = g_worker_count.fetch_add(1);
  if (i < kMaxWorkers) g_workers[i] = pid;
}

/// The batch's handler of SIGTERM, SIGINT and SIGHUP: the signal to every worker, then the
/// default action (the batch ends as the signal says).
void batchSignal(int sig) {
  const int n = std::min(g_worker_count.load(), kMaxWorkers);
  for (int i = 0; i < n; ++i)
    if (const pid_t p = g_workers[i].load(); p > 0) ::kill(p, SIGTERM);
  perception::removeOwnTemporaries();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

/// A worker's handler: its temporaries removed, then the end (no run folder written after).
void workerSignal(int sig) {
  perception::removeOwnTemporaries();
  ::_exit(128 + sig);
}

constexpr int kEndSignals[] = {SIGTERM, SIGINT, SIGHUP};

/// In a worker right after fork: its handlers, and it ends with its parent (PR_SET_PDEATHSIG;
/// a parent already gone is seen at once).
void workerSignals(pid_t parent) {
  for (const int sig : kEndSignals) std::signal(sig, workerSignal);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(1);
}

/// The batch's handlers while its workers run; the previous ones back after.
class WorkerSignals {
 public:
  WorkerSignals() {
    g_worker_count = 0;
    for (std::size_t i = 0; i < std::size(kEndSignals); ++i)
      previous_[i] = std::signal(kEndSignals[i], batchSignal);
  }
  ~WorkerSignals() {
    for (std::size_t i = 0; i < std::size(kEndSignals); ++i)
      std::signal(kEndSignals[i], previous_[i]);
    g_worker_count = 0;
  }
  WorkerSignals(const WorkerSignals&) = delete;
  WorkerSignals& operator=(const WorkerSignals&) = delete;

 private:
  void (*previous_[std::size(kEndSignals)])(int) = {};
};

RunOutcome runOne(const ManifestRow& row, const std::string& out, bool no_images, bool mcap) {
  RunOutcome o;
  o.id = row.id;
  const auto t0 = Clock::now();
  try {
    RunRequest req = row.request;
    req.keep_free_space = false;  // a batch saves no map
    if (!row.config.empty()) req.config = loadConfig(row.config);
    if (row.frame) req.config.perception.frame = *row.frame;
    capture::SwingOptions& w = req.config.capture.swing;
    if (!row.swing_model.empty()) w.model = capture::parseSwingModel(row.swing_model);
    if (row.swing_time) w.time = *row.swing_time, w.max_speed.reset();
    if (row.swing_max_speed) w.max_speed = *row.swing_max_speed, w.time.reset();
    if (row.swing_min_time) w.min_time = *row.swing_min_time;
    w.enabled = w.time.has_value() || w.max_speed.has_value();
    if ((req.stance || req.swing_start) && !w.enabled)
      throw Error(ErrorKind::kUsage,
                  "stance_* and swing_start_* need a swing: give swing_time or swing_max_speed");
    w.validate("swing.");
    if (no_images) req.config.report.images = false;
    req.parallel_report = false;
    const RunResult r = runPipeline(req);
    const std::string dir = out + "/" + row.id;
    // An earlier, incomplete attempt is replaced by the output set itself, under the folder's
    // lock (its files, and a dead writer's temporaries): never removed outside it, where a
    // second batch resuming the same folder may be writing.
    // With the set: what the run was made from, which --resume compares.
    std::vector<std::pair<std::string, std::string>> extra{{kInputsFile, inputsStamp(row)}};
    if (mcap) {
      McapOutput m;
      m.addRun(req, r);
      extra.emplace_back("footholds.mcap", m.bytes());
    }
    writeRunOutputs(dir, req, r, extra);
    recordOutcome(r, &o);
  } catch (const std::exception& e) {
    o.status = "failed";
    o.error = e.what();
    for (char& c : o.error)
      if (c == '\n') c = ' ';
  }
  o.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return o;
}

/// A worker process's report of one row, one line: "start K" when it takes row K, then
/// "done K <outcome>" (tab-separated fields).
std::string outcomeLine(std::size_t k, const RunOutcome& o) {
  auto clean = [](std::string t) {
    for (char& c : t)
      if (c == '\t' || c == '\n' || c == '\r') c = ' ';
    return t.empty() ? std::string("-") : t;
  };
  auto num = [](double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::string(b);
  };
  auto vec = [&](const std::optional<perception::Vec3>& v) {
    return v ? num(v->x) + "," + num(v->y) + "," + num(v->z) : std::string("-");
  };
  return "done\t" + std::to_string(k) + "\t" + clean(o.status) + "\t" + clean(o.error) + "\t" +
         std::to_string(o.candidates) + "\t" + std::to_string(o.feasible) + "\t" + num(o.ms) +
         "\t" + (o.stamp ? num(*o.stamp) : "-") + "\t" + vec(o.com) + "\t" + vec(o.vel) + "\n";
}

/// Reads outcomeLine's fields back; false when the line is not one.
bool parseOutcome(const std::string& line, std::size_t* k, RunOutcome* o) {
  std::vector<std::string> f;
  std::size_t a = 0;
  for (std::size_t b; (b = line.find('\t', a)) != std::string::npos; a = b + 1)
    f.push_back(line.substr(a, b - a));
  f.push_back(line.substr(a));
  if (f.size() != 10 || f[0] != "done") return false;
  auto dash = [](const std::string& t) { return t == "-" ? std::string() : t; };
  auto vec = [](const std::string& t) -> std::optional<perception::Vec3> {
    perception::Vec3 v;
    if (t == "-" || std::sscanf(t.c_str(), "%lf,%lf,%lf", &v.x, &v.y, &v.z) != 3)
      return std::nullopt;
    return v;
  };
  try {
    *k = std::stoul(f[1]);
    o->status = dash(f[2]);
    o->error = dash(f[3]);
    o->candidates = std::stoi(f[4]);
    o->feasible = std::stoi(f[5]);
    o->ms = std::stod(f[6]);
    if (f[7] != "-") o->stamp = std::stod(f[7]);
    o->com = vec(f[8]);
    o->vel = vec(f[9]);
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

/// Writes all of `text` to fd (a pipe); false if the reader is gone.
bool writeAll(int fd, const std::string& text) {
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

std::vector<ManifestRow> parseManifest(const std::string& text, const std::string& source,
                                       const std::string& base_dir) {
  std::istringstream in(text);
  std::string line;
  std::size_t lineno = 0;
  std::vector<std::string> header;
  std::map<std::string, std::size_t> col;
  static const char* kKnown[] = {
      "name",          "cloud",        "com_x",           "com_y",          "com_z",
      "vel_x",         "vel_y",        "vel_z",           "origin_x",       "origin_y",
      "origin_z",      "dir_x",        "dir_y",           "config",         "topic",
      "time",          "pose_x",       "pose_y",          "pose_z",         "pose_qx",
      "pose_qy",       "pose_qz",      "pose_qw",         "up_x",           "up_y",
      "up_z",          "level",        "fixed_frame",     "base_frame",     "com_offset_x",
      "com_offset_y",  "com_offset_z", "odom_topic",      "push_speed",     "fuse",
      "stance_x",      "stance_y",     "stance_z",        "swing_start_x",  "swing_start_y",
      "swing_start_z", "swing_time",   "swing_max_speed", "swing_min_time", "swing_model"};
  auto fail = [&](const std::string& what) {
    throw Error(ErrorKind::kUsage, source + ":" + std::to_string(lineno) + ": " + what);
  };
  std::vector<ManifestRow> rows;
  std::map<std::string, std::size_t> ids;
  while (std::getline(in, line)) {
    ++lineno;
    // A UTF-8 byte order mark (as spreadsheet programs write one) before the header.
    if (lineno == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> f = splitCsv(line);
    if (header.empty()) {
      header = f;
      for (std::size_t i = 0; i < header.size(); ++i) {
        if (std::find(std::begin(kKnown), std::end(kKnown), header[i]) == std::end(kKnown))
          fail("unknown column '" + header[i] + "'");
        if (col.count(header[i])) fail("column '" + header[i] + "' appears twice");
        col[header[i]] = i;
      }
      // The state columns: com_* and vel_*, unless the rows read it from their recordings.
      const bool recorded = col.count("fixed_frame") > 0;
      for (const char* need : {"cloud", "com_x", "com_y", "com_z", "vel_x", "vel_y", "vel_z"})
        if (!col.count(need) && (!recorded || std::string(need) == "cloud"))
          fail(std::string("the header has no '") + need + "' column");
      continue;
    }
    if (f.size() != header.size())
      fail("has " + std::to_string(f.size()) + " fields, the header " +
           std::to_string(header.size()));
    auto cell = [&](const char* name) -> std::string {
      const auto it = col.find(name);
      return it == col.end() ? "" : f[it->second];
    };
    auto number = [&](const char* name) {
      const std::string v = cell(name);
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !std::isfinite(d))
        fail(std::string("column '") + name + "' must be a number (got '" + v + "')");
      return d;
    };
    auto optionalTriple = [&](const char* a, const char* b,
                              const char* c) -> std::optional<perception::Vec3> {
      if (cell(a).empty() && cell(b).empty() && cell(c).empty()) return std::nullopt;
      return perception::Vec3{number(a), number(b), number(c)};
    };
    ManifestRow r;
    r.index = rows.size();
    r.line = lineno;
    r.signature = line;
    const std::string cloud = cell("cloud");
    if (cloud.empty()) fail("the cloud is empty");
    r.request.cloud = fs::path(cloud).is_absolute() ? cloud : (fs::path(base_dir) / cloud).string();
    if (cell("fixed_frame").empty() && cell("base_frame").empty()) {
      for (const char* k :
           {"com_offset_x", "com_offset_y", "com_offset_z", "odom_topic", "push_speed", "fuse"})
        if (!cell(k).empty())
          fail(std::string("column '") + k + "' needs fixed_frame and base_frame");
      r.request.com = {number("com_x"), number("com_y"), number("com_z")};
      r.request.vel = {number("vel_x"), number("vel_y"), number("vel_z")};
    } else {
      // The robot's state from the recording; vel_* (if given) is the push, added.
      perception::RecordingFrames fr;
      fr.fixed_frame = cell("fixed_frame");
      fr.base_frame = cell("base_frame");
      if (const auto o = optionalTriple("com_offset_x", "com_offset_y", "com_offset_z"))
        fr.com_offset = *o;
      fr.odom_topic = cell("odom_topic");
      if (!cell("push_speed").empty()) fr.push_speed = number("push_speed");
      if (!cell("fuse").empty()) {
        const double k = number("fuse");
        if (k != std::floor(k) || k < 1 || k > 1000)
          fail("column 'fuse' must be a whole number in [1, 1000] (got '" + cell("fuse") + "')");
        fr.fuse = static_cast<int>(k);
      }
      fr.push_velocity = optionalTriple("vel_x", "vel_y", "vel_z");
      if (!cell("com_x").empty() || !cell("com_y").empty() || !cell("com_z").empty())
        fail("com_* and fixed_frame: the CoM comes from the base frame (com_offset_*)");
      try {
        checkRecordingRequest(r.request.cloud, Config{}, fr);  // the row's config is read later
      } catch (const Error& e) {
        fail(e.what());
      }
      r.request.recording = fr;
    }
    r.request.sensor_origin = optionalTriple("origin_x", "origin_y", "origin_z");
    // The swing: the stance foot and the swing foot's start (world), its time or speed law.
    r.request.stance = optionalTriple("stance_x", "stance_y", "stance_z");
    r.request.swing_start = optionalTriple("swing_start_x", "swing_start_y", "swing_start_z");
    for (const auto& [name, out] : {std::make_pair("swing_time", &r.swing_time),
                                    std::make_pair("swing_max_speed", &r.swing_max_speed),
                                    std::make_pair("swing_min_time", &r.swing_min_time)})
      if (!cell(name).empty()) *out = number(name);
    if (r.swing_time && r.swing_max_speed)
      fail("columns 'swing_time' and 'swing_max_speed': give one (a fixed swing time, or the law)");
    r.swing_model = cell("swing_model");
    if (!r.swing_model.empty()) {
      try {
        (void)capture::parseSwingModel(r.swing_model);
      } catch (const Error& e) {
        fail(std::string("column 'swing_model': ") + e.what());
      }
    }
    if (!cell("dir_x").empty() || !cell("dir_y").empty())
      r.request.direction = std::make_pair(number("dir_x"), number("dir_y"));
    {
      // The frame columns: a pose (all seven), an up direction (all three), or level.
      perception::FrameOptions fr;
      const char* pose[] = {"pose_x",  "pose_y",  "pose_z", "pose_qx",
                            "pose_qy", "pose_qz", "pose_qw"};
      int given = 0;
      for (const char* k : pose) given += cell(k).empty() ? 0 : 1;
      if (given > 0) {
        if (given != 7) fail("a pose needs all seven columns pose_x .. pose_qw");
        std::array<double, 7> v{};
        for (int i = 0; i < 7; ++i) v[static_cast<std::size_t>(i)] = number(pose[i]);
        fr.pose = v;
      }
      if (const auto up = optionalTriple("up_x", "up_y", "up_z"))
        fr.up = std::array<double, 3>{up->x, up->y, up->z};
      const std::string lv = cell("level");
      if (!lv.empty()) {
        if (lv != "true" && lv != "false" && lv != "1" && lv != "0")
          fail("column 'level' must be true, false, 1 or 0 (got '" + lv + "')");
        fr.level = lv == "true" || lv == "1";
      }
      if (fr.given()) {
        try {
          fr.validate();
        } catch (const Error& e) {
          fail(e.what());
        }
        r.frame = fr;
      }
    }
    const std::string cfg = cell("config");
    if (!cfg.empty())
      r.config = fs::path(cfg).is_absolute() ? cfg : (fs::path(base_dir) / cfg).string();
    if (!cell("topic").empty() || !cell("time").empty()) {
      perception::BagQuery q;
      q.topic = cell("topic");
      if (!cell("time").empty()) q.time = number("time");
      r.request.bag = q;
    }
    char id[32];
    std::snprintf(id, sizeof id, "run-%04zu", r.index);
    r.id = cell("name").empty() ? id : cell("name");
    // A run's name is its folder, a cell of summary.csv and a link of index.html: a plain
    // name, not the batch's own files, nothing a spreadsheet runs as a formula.
    const std::string lower = lowerCase(r.id);
    auto endsWith = [&](const char* tail) {
      const std::size_t n = std::strlen(tail);
      return lower.size() >= n && lower.compare(lower.size() - n, n, tail) == 0;
    };
    bool plain =
        !r.id.empty() && r.id.size() <= 200 && r.id.find_first_of("/\\") == std::string::npos;
    for (const char ch : r.id)
      plain = plain && static_cast<unsigned char>(ch) >= 0x20 && ch != 0x7f;
    if (!plain || r.id[0] == '.')
      fail("the name '" + r.id.substr(0, 60) +
           "' is not a plain folder name (at most 200 characters, no '/', '\\', control "
           "characters or leading '.')");
    if (std::strchr("=+-@", r.id[0]))
      fail("the name '" + r.id.substr(0, 60) + "' starts with '" + r.id.substr(0, 1) +
           "', which a spreadsheet reads as a formula");
    if (endsWith(".csv") || endsWith(".html"))
      fail("the name '" + r.id.substr(0, 60) +
           "' ends in .csv or .html, as the batch's summary and index do");
    auto claim = [&](const std::string& name) {
      const auto it = ids.find(name);
      if (it != ids.end())
        fail("the name '" + name + "' is used twice (also by line " + std::to_string(it->second) +
             "; a recording row's runs are named NAME-msg-NNNN)");
      ids[name] = lineno;
    };
    claim(r.id);
    // A bag row without a time: one run per message of its topic (when the bag can be read;
    // otherwise the row stays one run, whose error is recorded when it runs).
    const std::string& c = r.request.cloud;
    if (isRecording(c) && r.request.bag && !r.request.bag->time && !r.request.bag->topic.empty()) {
      std::vector<perception::BagMessage> msgs;
      try {
        msgs = perception::listBagMessages(c, r.request.bag->topic);
      } catch (const Error&) {
      }
      for (const perception::BagMessage& m : msgs) {
        ManifestRow one = r;
        one.index = rows.size();
        std::snprintf(id, sizeof id, "-msg-%04zu", m.index);
        one.id = r.id + id;
        claim(one.id);
        one.request.bag->message = m.index;
        rows.push_back(one);
      }
      if (!msgs.empty()) continue;
    }
    r.index = rows.size();
    rows.push_back(std::move(r));
  }
  if (header.empty()) throw Error(ErrorKind::kInput, source + ": the manifest is empty");
  return rows;
}

std::vector<ManifestRow> loadManifest(const std::string& path) {
  const std::string base =
      fs::path(path).has_parent_path() ? fs::path(path).parent_path().string() : ".";
  return parseManifest(readFile(path), path, base);
}

std::pair<int, int> parseShard(const std::string& text) {
  // Digits only, each number at most 1,000,000 (sscanf's %d overflows silently).
  auto number = [](const std::string& t, long* out) {
    if (t.empty() || t.size() > 7 || t.find_first_not_of("0123456789") != std::string::npos)
      return false;
    *out = std::stol(t);
    return *out <= 1000000;
  };
  const std::size_t slash = text.find('/');
  long k = -1, n = -1;
  if (slash == std::string::npos || !number(text.substr(0, slash), &k) ||
      !number(text.substr(slash + 1), &n) || n < 1 || k >= n)
    throw Error(ErrorKind::kUsage, "--shard expects K/N with 0 <= K < N <= 1000000 (got '" +
                                       text.substr(0, 40) + "')");
  return {static_cast<int>(k), static_cast<int>(n)};
}

bool runIsComplete(const std::string& dir, RunOutcome* outcome) {
  std::error_code ec;
  try {
    const nlohmann::json m =
        nlohmann::json::parse(readFile(dir + "/footholds.json", std::size_t{4} << 30));
    if (m.value("schema", "") != "footholds.map/1") return false;
    // The images too, unless the run was made without them.
    const bool images = !(m.contains("report") && m["report"].value("images", true) == false);
    if (images && (!fs::exists(dir + "/report.png", ec) || !fs::exists(dir + "/topdown.png", ec)))
      return false;
    if (outcome) {
      outcome->candidates = m["capture"]["summary"]["candidates"].get<int>();
      outcome->feasible = m["capture"]["summary"]["feasible"].get<int>();
      const nlohmann::json& in = m["input"];
      if (in.contains("bag") && in["bag"].contains("stamp"))
        outcome->stamp = in["bag"]["stamp"].get<double>();
      const nlohmann::json& pp = m["push_plane"];
      auto v3 = [](const nlohmann::json& a) {
        return perception::Vec3{a[0].get<double>(), a[1].get<double>(), a[2].get<double>()};
      };
      if (pp.contains("com")) outcome->com = v3(pp["com"]);
      if (pp.contains("velocity")) outcome->vel = v3(pp["velocity"]);
    }
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

BatchSummary runBatch(const std::vector<ManifestRow>& all, const BatchOptions& opt,
                      std::ostream& progress) {
  FOOTHOLDS_REQUIRE(opt.shards >= 1 && opt.shard >= 0 && opt.shard < opt.shards,
                    "--shard must be K/N with 0 <= K < N");
  FOOTHOLDS_REQUIRE(opt.jobs >= 0 && opt.jobs <= 1024, "--jobs must be in [1, 1024]");
  std::error_code ec;
  fs::create_directories(opt.out, ec);
  if (ec || !fs::is_directory(opt.out))
    throw Error(ErrorKind::kInput, "cannot use '" + opt.out + "' as the output directory");

  setImageThreads(1);  // the workers are the parallelism
  std::vector<const ManifestRow*> rows;
  for (const ManifestRow& r : all)
    if (static_cast<int>(r.index % static_cast<std::size_t>(opt.shards)) == opt.shard)
      rows.push_back(&r);
  BatchSummary sum;
  sum.runs.resize(rows.size());
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    RunOutcome o;
    o.id = rows[i]->id;
    if (opt.resume && runIsComplete(opt.out + "/" + rows[i]->id, &o) &&
        inputsUnchanged(*rows[i], opt.out + "/" + rows[i]->id)) {
      o.status = "resumed";
      sum.runs[i] = o;
    } else {
      todo.push_back(i);
    }
  }
  const int workers = std::max(
      1,
      std::min<int>(opt.jobs > 0 ? opt.jobs : static_cast<int>(std::thread::hardware_concurrency()),
                    static_cast<int>(std::max<std::size_t>(1, todo.size()))));
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::size_t done = 0, failed = 0;
  const auto t0 = Clock::now();
  auto report = [&](bool final) {  // caller holds mu
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::size_t total = todo.size();
    if (opt.quiet) return;
    if (opt.progress_bar) {
      const int width = 30;
      const int fill = total ? static_cast<int>(width * done / total) : width;
      const double eta =
          done ? s / static_cast<double>(done) * static_cast<double>(total - done) : 0.0;
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "\rfootholds: batch [%s%s] %zu/%zu runs, %zu failed, %.0f s, eta %.0f s ",
                    std::string(static_cast<std::size_t>(fill), '#').c_str(),
                    std::string(static_cast<std::size_t>(width - fill), '.').c_str(), done, total,
                    failed, s, eta);
      progress << buf << (final ? "\n" : "") << std::flush;
    } else if (!final) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "footholds: batch: %zu/%zu runs done, %zu failed, %.1f s\n",
                    done, total, failed, s);
      progress << buf << std::flush;
    }
  };
  // The outcome of todo[k], from a worker thread or process (caller holds mu).
  auto finish = [&](std::size_t k, RunOutcome o) {
    const std::size_t i = todo[k];
    o.id = rows[i]->id;
    sum.runs[i] = std::move(o);
    ++done;
    failed += sum.runs[i].status == "failed";
    report(false);
  };
  if (opt.processes && workers > 1) {
    // Worker processes: they take rows from one counter in shared memory and report each
    // row on their pipe; the progress and the outcomes are this process's.
    void* shared = ::mmap(nullptr, sizeof(std::atomic<std::size_t>), PROT_READ | PROT_WRITE,
                          MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (shared == MAP_FAILED) throw Error(ErrorKind::kInternal, "batch: no shared memory");
    auto* counter = new (shared) std::atomic<std::size_t>(0);
    struct Worker {
      pid_t pid = -1;
      int fd = -1;
      std::string buffer;
      std::optional<std::size_t> current;  ///< the row it took and has not reported
    };
    std::vector<Worker> ws(static_cast<std::size_t>(workers));
    progress.flush();
    // A signal that ends the batch ends its workers too (each removes its temporaries).
    const pid_t parent = ::getpid();
    const WorkerSignals guard;
    for (Worker& w : ws) {
      int fds[2];
      if (::pipe(fds) != 0) break;
      const pid_t pid = ::fork();
      if (pid == 0) {  // the worker
        workerSignals(parent);
        ::close(fds[0]);
        for (std::size_t k; (k = counter->fetch_add(1)) < todo.size();) {
          if (!writeAll(fds[1], "start\t" + std::to_string(k) + "\n")) ::_exit(1);
          const RunOutcome o = runOne(*rows[todo[k]], opt.out, opt.no_images, opt.mcap);
          if (!writeAll(fds[1], outcomeLine(k, o))) ::_exit(1);
        }
        ::_exit(0);  // no destructors, no atexit: the parent owns everything
      }
      ::close(fds[1]);
      if (pid < 0) {
        ::close(fds[0]);
        break;
      }
      w.pid = pid, w.fd = fds[0];
      trackWorker(pid);
    }
    std::vector<bool> reported(todo.size(), false);
    for (;;) {
      std::vector<pollfd> pfds;
      std::vector<Worker*> who;
      for (Worker& w : ws)
        if (w.fd >= 0) pfds.push_back({w.fd, POLLIN, 0}), who.push_back(&w);
      if (pfds.empty()) break;
      if (::poll(pfds.data(), pfds.size(), -1) < 0 && errno != EINTR) break;
      for (std::size_t j = 0; j < pfds.size(); ++j) {
        if (!(pfds[j].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        Worker& w = *who[j];
        char b[4096];
        const ssize_t n = ::read(w.fd, b, sizeof b);
        if (n < 0 && errno == EINTR) continue;
        if (n > 0) {
          w.buffer.append(b, static_cast<std::size_t>(n));
          for (std::size_t nl; (nl = w.buffer.find('\n')) != std::string::npos;) {
            const std::string line = w.buffer.substr(0, nl);
            w.buffer.erase(0, nl + 1);
            std::size_t k = 0;
            RunOutcome o;
            if (line.rfind("start\t", 0) == 0) {
              w.current = std::stoul(line.substr(6));
            } else if (parseOutcome(line, &k, &o) && k < todo.size() && !reported[k]) {
              reported[k] = true;
              w.current.reset();
              const std::lock_guard<std::mutex> lock(mu);
              finish(k, std::move(o));
            }
          }
          continue;
        }
        // The worker is done, or died: a row it took and did not report failed with it.
        ::close(w.fd);
        w.fd = -1;
        int status = 0;
        ::waitpid(w.pid, &status, 0);
        if (w.current && *w.current < todo.size() && !reported[*w.current]) {
          reported[*w.current] = true;
          RunOutcome o;
          o.status = "failed";
          o.error =
              WIFSIGNALED(status)
                  ? "the worker process died (signal " + std::to_string(WTERMSIG(status)) + ")"
                  : "the worker process exited " + std::to_string(WEXITSTATUS(status)) +
                        " during the run";
          const std::lock_guard<std::mutex> lock(mu);
          finish(*w.current, std::move(o));
        }
      }
    }
    ::munmap(shared, sizeof(std::atomic<std::size_t>));
    // Rows no worker took (every fork failed): run them here.
    for (std::size_t k = 0; k < todo.size(); ++k)
      if (!reported[k]) {
        const std::lock_guard<std::mutex> lock(mu);
        finish(k, runOne(*rows[todo[k]], opt.out, opt.no_images, opt.mcap));
      }
  }
  std::vector<std::thread> pool;
  for (int w = 0; w < (opt.processes && workers > 1 ? 0 : workers); ++w) {
    pool.emplace_back([&] {
      for (std::size_t k; (k = next.fetch_add(1)) < todo.size();) {
        RunOutcome o = runOne(*rows[todo[k]], opt.out, opt.no_images, opt.mcap);
        const std::lock_guard<std::mutex> lock(mu);
        finish(k, std::move(o));
      }
    });
  }
  for (std::thread& t : pool) t.join();
  {
    std::lock_guard<std::mutex> lock(mu);
    if (opt.progress_bar) report(true);
  }
  sum.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  // summary.csv and index.html (per shard when sharded), each written whole.
  const std::string suffix =
      opt.shards > 1 ? "-" + std::to_string(opt.shard) + "-of-" + std::to_string(opt.shards) : "";
  writeBatchIndex(opt.out, suffix, sum);
  return sum;
}

void recordOutcome(const RunResult& r, RunOutcome* o) {
  o->status = "ok";
  o->candidates = static_cast<int>(r.capture.candidates.size());
  o->feasible = r.feasibleCount();
  o->stamp = r.perception.stamp;
  o->com = r.plane.com();
  o->vel = r.plane.velocity();
}

BatchSummary mergeBatchShards(const std::vector<ManifestRow>& rows, const std::string& dir) {
  auto bad = [&](const std::string& what) {
    throw Error(ErrorKind::kInput, "batch --merge: " + what);
  };
  // The shard files, and N.
  std::map<long, std::string> shards;
  long n = -1;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    long k = 0, of = 0;
    char tail[8] = {};
    if (std::sscanf(name.c_str(), "summary-%ld-of-%ld.cs%1s", &k, &of, tail) != 3 ||
        std::string(tail) != "v" ||
        name != "summary-" + std::to_string(k) + "-of-" + std::to_string(of) + ".csv")
      continue;
    if (of < 1 || k < 0 || k >= of) bad("'" + name + "' is not a shard file of a valid K-of-N");
    if (n >= 0 && of != n)
      bad("the shards disagree: '" + name + "' is of " + std::to_string(of) + ", another of " +
          std::to_string(n));
    n = of;
    shards[k] = e.path().string();
  }
  if (ec) bad("cannot read '" + dir + "': " + ec.message());
  if (n < 0) bad("no shard summaries (summary-K-of-N.csv) in '" + dir + "'");
  for (long k = 0; k < n; ++k)
    if (!shards.count(k))
      bad("shard " + std::to_string(k) + " of " + std::to_string(n) + " is missing (no " + dir +
          "/summary-" + std::to_string(k) + "-of-" + std::to_string(n) + ".csv)");
  // Each shard's outcomes by run.
  const std::string header =
      "run,status,error,feasible,candidates,time_ms,stamp,com_x,com_y,com_z,vel_x,vel_y,vel_z";
  std::vector<std::map<std::string, RunOutcome>> by_shard(static_cast<std::size_t>(n));
  for (const auto& shard : shards) {
    const long k = shard.first;
    const std::string& path = shard.second;  // (a lambda below names it: no structured binding)
    std::istringstream in(readFile(path));
    std::string line;
    if (!std::getline(in, line) || (line.empty() ? line : line.substr(0, header.size())) != header)
      bad("'" + path + "' is not a batch summary (its header is not footholds batch's)");
    for (std::size_t no = 2; std::getline(in, line); ++no) {
      if (line.empty()) continue;
      const std::vector<std::string> f = splitCsv(line);
      auto where = [&] { return "'" + path + "' line " + std::to_string(no); };
      if (f.size() != 13) bad(where() + " has " + std::to_string(f.size()) + " fields, not 13");
      RunOutcome o;
      o.id = f[0], o.status = f[1], o.error = f[2];
      try {
        o.feasible = std::stoi(f[3]);
        o.candidates = std::stoi(f[4]);
        o.ms = f[5].empty() ? 0.0 : std::stod(f[5]);
        if (!f[6].empty()) o.stamp = std::stod(f[6]);
        for (int v = 0; v < 2; ++v) {
          const std::size_t at = 7 + 3 * static_cast<std::size_t>(v);
          if (f[at].empty()) continue;
          const perception::Vec3 x{std::stod(f[at]), std::stod(f[at + 1]), std::stod(f[at + 2])};
          (v == 0 ? o.com : o.vel) = x;
        }
      } catch (const std::exception&) {
        bad(where() + " holds a field that is not a number");
      }
      // nan and inf read as numbers: not what a batch writes.
      bool finite = std::isfinite(o.ms) && (!o.stamp || std::isfinite(*o.stamp));
      for (const std::optional<perception::Vec3>& v : {o.com, o.vel})
        finite =
            finite && (!v || (std::isfinite(v->x) && std::isfinite(v->y) && std::isfinite(v->z)));
      if (!finite) bad(where() + " holds a number that is not finite");
      // An error cell as the batch writes its own: never a formula (a shard could be edited).
      if (o.error.size() > 1 && o.error.front() == '\'' &&
          notFormula(o.error.substr(1)) != o.error.substr(1))
        o.error.erase(0, 1);
      if (o.status != "ok" && o.status != "failed" && o.status != "resumed")
        bad(where() + ": unknown status '" + o.status.substr(0, 24) + "'");
      if (!by_shard[static_cast<std::size_t>(k)].emplace(o.id, o).second)
        bad(where() + ": run '" + o.id.substr(0, 64) + "' appears twice");
    }
  }
  BatchSummary sum;
  for (const ManifestRow& r : rows) {
    const auto k = static_cast<std::size_t>(r.index % static_cast<std::size_t>(n));
    auto it = by_shard[k].find(r.id);
    if (it == by_shard[k].end())
      bad("run '" + r.id + "' (manifest line " + std::to_string(r.line) +
          ") is missing from shard " + std::to_string(k) + " of " + std::to_string(n));
    sum.runs.push_back(it->second);
    by_shard[k].erase(it);
  }
  for (std::size_t k = 0; k < by_shard.size(); ++k)
    if (!by_shard[k].empty())
      bad("shard " + std::to_string(k) + " holds run '" + by_shard[k].begin()->first.substr(0, 64) +
          "', which is not in the manifest (a different manifest?)");
  writeBatchIndex(dir, "", sum);
  return sum;
}

void writeBatchIndex(const std::string& out, const std::string& suffix, BatchSummary& sum) {
  sum.ok = sum.failed = sum.resumed = 0;
  for (const RunOutcome& o : sum.runs) {
    sum.ok += o.status == "ok";
    sum.failed += o.status == "failed";
    sum.resumed += o.status == "resumed";
  }
  std::ostringstream csv;
  csv << "run,status,error,feasible,candidates,time_ms,stamp,com_x,com_y,com_z,vel_x,vel_y,vel_z\n";
  auto num = [](double v, const char* f) {
    char b[48];
    std::snprintf(b, sizeof b, f, v);
    return std::string(b);
  };
  for (const RunOutcome& o : sum.runs) {
    csv << csvField(o.id) << ',' << o.status << ',' << csvField(notFormula(o.error)) << ','
        << o.feasible << ',' << o.candidates << ','
        << (o.status == "resumed" ? "" : num(o.ms, "%.1f")) << ','
        << (o.stamp ? num(*o.stamp, "%.6f") : "");
    for (const std::optional<perception::Vec3>& v : {o.com, o.vel})
      for (int k = 0; k < 3; ++k)
        csv << ',' << (v ? num(k == 0 ? v->x : k == 1 ? v->y : v->z, "%.6f") : "");
    csv << '\n';
  }
  sum.summary_csv = out + "/summary" + suffix + ".csv";
  writeFileAtomically(sum.summary_csv, csv.str());
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>footholds batch</title>\n"
       "<style>body{font-family:sans-serif} td{vertical-align:top;padding:6px} "
       ".failed{color:#b00} img{border:1px solid #ccc}</style></head><body>\n"
    << "<h1>footholds batch</h1>\n<p>" << sum.runs.size() << " runs: " << sum.ok << " ok, "
    << sum.resumed << " complete from an earlier batch, " << sum.failed << " failed.</p>\n"
    << timePlot(sum.runs)
    << "<table>\n<tr><th>run</th><th>status</th><th>feasible / candidates</th><th>side view</th>"
       "<th>top view</th><th>atlas</th></tr>\n";
  for (const RunOutcome& o : sum.runs) {
    const std::string id = html(o.id), link = percentEncode(o.id);
    if (o.status == "failed") {
      h << "<tr><td>" << id
        << "</td><td class=\"failed\">failed</td><td colspan=4 class=\"failed\">" << html(o.error)
        << "</td></tr>\n";
    } else {
      // "./": a name such as "javascript:..." stays a relative path, not a URL scheme.
      h << "<tr><td><a href=\"./" << link << "/footholds.json\">" << id << "</a></td><td>"
        << o.status << "</td><td>" << o.feasible << " / " << o.candidates << "</td>";
      std::error_code png_ec;
      if (fs::exists(out + "/" + o.id + "/report.png", png_ec)) {
        h << "<td><a href=\"./" << link << "/report.png\"><img src=\"./" << link
          << "/report.png\" width=\"480\"></a></td><td><a href=\"./" << link
          << "/topdown.png\"><img src=\"./" << link << "/topdown.png\" width=\"360\"></a></td>";
      } else {
        h << "<td colspan=2>no images (report.images: false)</td>";
      }
      // An atlas written into the run's folder (footholds atlas --out there): its page and
      // its pictures.
      std::string atlas;
      std::error_code atlas_ec;
      if (fs::exists(out + "/" + o.id + "/atlas.html", atlas_ec))
        atlas += "<a href=\"./" + link + "/atlas.html\">atlas page</a>";
      for (const char* pic : {"atlas.png", "polar.png"})
        if (fs::exists(out + "/" + o.id + "/" + pic, atlas_ec))
          atlas += (atlas.empty() ? "" : "<br>") + ("<a href=\"./" + link + "/" + pic + "\">") +
                   pic + "</a>";
      h << "<td>" << (atlas.empty() ? "-" : atlas) << "</td></tr>\n";
    }
  }
  h << "</table>\n</body></html>\n";
  sum.index_html = out + "/index" + suffix + ".html";
  writeFileAtomically(sum.index_html, h.str());
}

}  // namespace footholds::pipeline
