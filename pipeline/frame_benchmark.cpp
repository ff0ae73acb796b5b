// A frame to footholds on one CPU core, as `footholds run` does it: each run a fresh process
// (its start-up, its first touch of memory and its exit included, as a user pays them),
// against the floors measured in the same run: a plain read(2) of the same file into a fresh
// buffer, and one pass over a fresh mapping of it. Prints, per cloud, the floors, each stage
// (from footholds.json), the whole wall time, page faults and peak memory, and the ratios the
// targets are stated in:
//   load / floor <= 2, (frame + filter + octomap + slice) / floor <= 5,
//   whole / floor <= 10, whole <= 3 x the mapping's pass and whole < 33 ms (the 300k frame,
//   images off), images <= the rest of the run.
// With --large, synthetic 20 x 20 m sites of 1M, 10M and 50M points: points per second and
// peak RSS against 1.5 x the file size + 200 MB.
//   frame_benchmark [--real DIR] [--reps N] [--quick] [--large] [--core C] [--bin PATH]
#include <fcntl.h>
#include <lzf.h>
#include <sched.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "datasets/scenes.h"

extern char** environ;

namespace {

using footholds::perception::Point3f;
using footholds::perception::Vec3;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// The floor: the whole file read(2) into a fresh anonymous buffer (4 KiB pages, as a plain
/// program gets them), the page cache warm.
double floorMs(const std::string& path) {
  const auto t0 = std::chrono::steady_clock::now();
  const int fd = ::open(path.c_str(), O_RDONLY);
  struct stat st {};
  if (fd < 0 || ::fstat(fd, &st) != 0) {
    std::fprintf(stderr, "frame_benchmark: cannot read %s\n", path.c_str());
    std::exit(1);
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  void* p = ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  std::size_t got = 0;
  while (got < size) {
    const ssize_t r = ::read(fd, static_cast<char*>(p) + got, size - got);
    if (r <= 0) break;
    got += static_cast<std::size_t>(r);
  }
  ::close(fd);
  const double ms = msSince(t0);
  ::munmap(p, size);
  return ms;
}

struct Run {
  double wall_ms = 0;
  long minflt = 0, maxrss_kb = 0;
  nlohmann::json timings;
  int status = 0;
};

/// Starts argv[0] with argv, waits: its wall time, status and rusage.
Run spawnAndWait(char** argv) {
  Run r;
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv, environ) != 0) {
    std::fprintf(stderr, "frame_benchmark: cannot start %s\n", argv[0]);
    std::exit(1);
  }
  int status = 0;
  struct rusage ru {};
  ::wait4(pid, &status, 0, &ru);
  r.wall_ms = msSince(t0);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.minflt = ru.ru_minflt;
  r.maxrss_kb = ru.ru_maxrss;
  return r;
}

/// The floor of any reader that touches every point: a fresh minimal process (mmap_pass)
/// that maps the file read-only and reads every word of it once, its wall time.
double mmapFloorMs(const std::string& path) {
  std::string prog = FOOTHOLDS_MMAP_PASS, file = path;
  char* argv[] = {prog.data(), file.data(), nullptr};
  const Run r = spawnAndWait(argv);
  if (r.status != 0) {
    std::fprintf(stderr, "frame_benchmark: mmap_pass %s exited %d\n", path.c_str(), r.status);
    std::exit(1);
  }
  return r.wall_ms;
}

/// One `footholds run` in a fresh process. It is started by a launcher (this program again,
/// `--launch`, before it allocates anything): a process's peak RSS starts from the memory of
/// the process that exec'd it, and this one holds the frame.
Run runOnce(const std::string& self, const std::string& bin, const std::vector<std::string>& args,
            const std::string& out) {
  const std::string report = out + ".launch";
  std::vector<std::string> all{self, "--launch", report, bin, "run"};
  all.insert(all.end(), args.begin(), args.end());
  all.insert(all.end(), {"--out", out, "-q"});
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  if (spawnAndWait(argv.data()).status != 0) std::exit(1);
  Run r;
  std::ifstream l(report);
  l >> r.wall_ms >> r.status >> r.minflt >> r.maxrss_kb;
  std::ifstream f(out + "/footholds.json");
  if (r.status == 0 && f) r.timings = nlohmann::json::parse(f).at("timings_ms");
  return r;
}

struct Case {
  std::string name, path;
  std::vector<std::string> args;  ///< --com, --vel, ...
};

std::string triple(const Vec3& v) {
  std::ostringstream s;
  s.precision(9);
  s << v.x << ',' << v.y << ',' << v.z;
  return s.str();
}

// --- the synthetic frame in every format the loader reads ---

void writeText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string pcdHeader(std::size_t n, const char* data) {
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
       "TYPE F F F\nCOUNT 1 1 1\nWIDTH "
    << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA " << data << "\n";
  return h.str();
}

void writeAscii(const std::vector<Point3f>& pts, const std::string& path) {
  std::string s = pcdHeader(pts.size(), "ascii");
  char b[96];
  for (const Point3f& p : pts) {
    std::snprintf(b, sizeof b, "%.9g %.9g %.9g\n", p.x, p.y, p.z);
    s += b;
  }
  writeText(path, s);
}

void writeCompressed(const std::vector<Point3f>& pts, const std::string& path) {
  const std::size_t n = pts.size();
  std::vector<float> cols(3 * n);  // field by field
  for (std::size_t i = 0; i < n; ++i)
    cols[i] = pts[i].x, cols[n + i] = pts[i].y, cols[2 * n + i] = pts[i].z;
  const auto raw = static_cast<unsigned>(cols.size() * 4);
  std::vector<char> packed(raw + raw / 16 + 64);
  const unsigned c =
      lzf_compress(cols.data(), raw, packed.data(), static_cast<unsigned>(packed.size()));
  std::string s = pcdHeader(n, "binary_compressed");
  s.append(reinterpret_cast<const char*>(&c), 4).append(reinterpret_cast<const char*>(&raw), 4);
  s.append(packed.data(), c);
  writeText(path, s);
}

void writePly(const std::vector<Point3f>& pts, const std::string& path) {
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\nelement vertex " << pts.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  std::string s = h.str();
  s.append(reinterpret_cast<const char*>(pts.data()), pts.size() * sizeof(Point3f));
  writeText(path, s);
}

/// A 20 x 20 m site of n points (binary PCD, written in pieces): a floor with a flight of
/// 0.15 m steps every 0.3 m from x = 2, range noise 5 mm. The CoM stands at (0, 0, 1).
void writeSite(std::size_t n, const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  f << pcdHeader(n, "binary");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> u(-10.f, 10.f);
  std::normal_distribution<float> noise(0.f, 0.005f);
  std::vector<Point3f> buf;
  for (std::size_t i = 0; i < n;) {
    buf.clear();
    for (; i < n && buf.size() < (1u << 20); ++i) {
      const float x = u(rng), y = u(rng);
      const float step = x < 2.f ? 0.f : std::min(std::floor((x - 2.f) / 0.3f) + 1.f, 10.f);
      buf.push_back({x, y, 0.15f * step + noise(rng)});
    }
    f.write(reinterpret_cast<const char*>(buf.data()),
            static_cast<std::streamsize>(buf.size() * sizeof(Point3f)));
  }
}

std::size_t fileSize(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<std::size_t>(st.st_size) : 0;
}

double t(const Run& r, const char* k) { return r.timings.value(k, 0.0); }

}  // namespace

int main(int argc, char** argv) {
  if (argc > 3 && !std::strcmp(argv[1], "--launch")) {  // see runOnce
    const Run r = spawnAndWait(argv + 3);
    std::FILE* f = std::fopen(argv[2], "w");
    if (!f) return 1;
    std::fprintf(f, "%.6f %d %ld %ld\n", r.wall_ms, r.status, r.minflt, r.maxrss_kb);
    return std::fclose(f) == 0 ? 0 : 1;
  }
  std::string real = FOOTHOLDS_REAL_DATA, bin = FOOTHOLDS_CLI;
  int reps = 11, core = 0;
  bool quick = false, large = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--real") && i + 1 < argc)
      real = argv[++i];
    else if (!std::strcmp(argv[i], "--bin") && i + 1 < argc)
      bin = argv[++i];
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc)
      reps = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--core") && i + 1 < argc)
      core = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--quick"))
      quick = true, reps = 1;
    else if (!std::strcmp(argv[i], "--large"))
      large = true;
    else {
      std::fprintf(stderr,
                   "usage: frame_benchmark [--real DIR] [--reps N] [--quick] [--large] "
                   "[--core C] [--bin PATH]\n");
      return 2;
    }
  }
  if (core >= 0) {  // one core, for this process and the runs it starts
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(core, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0)
      std::fprintf(stderr, "frame_benchmark: cannot pin to core %d: %s\n", core,
                   std::strerror(errno));
  }
  char self_path[4096] = {};
  if (::readlink("/proc/self/exe", self_path, sizeof self_path - 1) <= 0) return 1;
  const std::string self = self_path;
  const std::string dir = "/tmp/footholds_frame_benchmark";
  std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
  const std::string out = dir + "/out";

  // The 300k frame, in the four formats.
  using namespace footholds;
  const datasets::BenchmarkFrame b = datasets::writeBenchmarkFrame(dir + "/frame.pcd");
  const auto loaded = perception::loadInput(b.path);
  const std::vector<Point3f> pts = loaded.cloud->points();
  const std::vector<std::string> frame_args = {
      "--com",           "0,0,1",
      "--vel",           triple({2.0 * b.direction.first, 2.0 * b.direction.second, 0.0}),
      "--sensor-origin", triple(b.sensor_origin)};
  std::vector<Case> cases;
  auto add = [&](std::string name, std::string path, std::vector<std::string> args) {
    cases.push_back({std::move(name), std::move(path), std::move(args)});
  };
  add("frame_binary", b.path, frame_args);
  if (!quick) {
    writeCompressed(pts, dir + "/frame_compressed.pcd");
    writeAscii(pts, dir + "/frame_ascii.pcd");
    writePly(pts, dir + "/frame.ply");
    add("frame_compr", dir + "/frame_compressed.pcd", frame_args);
    add("frame_ascii", dir + "/frame_ascii.pcd", frame_args);
    add("frame_ply", dir + "/frame.ply", frame_args);
    add("ori_stairs", real + "/ori_entrance_stairs_06.pcd",
        {"--com", "1.6,0.85,1.5", "--vel", "1.2,0,0", "--sensor-origin", "-0.029,-0.006,0.988"});
    add("drc_tilted", real + "/drc_tilted_steps.pcd",
        {"--com", "0.8,0,1.0", "--vel", "1.5,0,0", "--sensor-origin", "0.248,0.012,1.806"});
    add("drc_blocks", real + "/drc_cinder_blocks_close.pcd",
        {"--com", "0.5,0,1.0", "--vel", "1.5,0,0", "--sensor-origin", "-0.029,-0.006,0.088"});
    add("grid_stairs", real + "/quadruped_grid_stairs.pcd",
        {"--com", "-0.2,0,0.3", "--vel", "1,0,0"});
  }
  if (large)
    for (std::size_t n : {1000000ul, 10000000ul, 50000000ul}) {
      const std::string p = dir + "/site_" + std::to_string(n / 1000000) + "M.pcd";
      std::fprintf(stderr, "frame_benchmark: writing %s\n", p.c_str());
      writeSite(n, p);
      add("site_" + std::to_string(n / 1000000) + "M", p,
          {"--com", "0,0,1", "--vel", "1.5,0,0", "--sensor-origin", "-1,0,1.5"});
    }

  // The machine's cost of a process at all: /bin/true started and reaped the same way.
  std::vector<double> trivial;
  for (int i = 0; i < std::max(3, reps); ++i) {
    char t[] = "/bin/true";
    char* targv[] = {t, nullptr};
    trivial.push_back(spawnAndWait(targv).wall_ms);
  }
  std::printf(
      "one core (%d); each run a fresh `footholds run --no-images` process; medians of %d\n", core,
      reps);
  std::printf("a trivial process (/bin/true) takes %.2f ms here: part of every `whole`\n",
              median(trivial));
  std::printf("%-12s %9s %7s %6s | %6s %5s | %7s %5s | %7s %5s %5s | %6s %6s %6s\n", "cloud",
              "points", "floor", "mmap", "load", "x", "f+o+s", "x", "whole", "x", "xmmap", "faults",
              "RSS MB", "Mpt/s");
  bool failed = false;
  double frame_rest = 0;
  for (const Case& c : cases) {
    const bool big = c.name.rfind("site_", 0) == 0;
    const int n = big ? std::min(reps, 3) : reps;
    std::vector<double> fl, mfl, load, fos, whole, faults, rss;
    Run last;
    std::vector<std::string> args{c.path};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.push_back("--no-images");
    for (int i = 0; i < n; ++i) {
      fl.push_back(floorMs(c.path));
      mfl.push_back(mmapFloorMs(c.path));
      last = runOnce(self, bin, args, out);
      if (last.status != 0) {
        std::fprintf(stderr, "frame_benchmark: %s: footholds exited %d\n", c.name.c_str(),
                     last.status);
        failed = true;
        break;
      }
      load.push_back(t(last, "load"));
      fos.push_back(t(last, "frame") + t(last, "filter") + t(last, "octomap") + t(last, "slice"));
      whole.push_back(last.wall_ms);
      faults.push_back(static_cast<double>(last.minflt));
      rss.push_back(static_cast<double>(last.maxrss_kb) / 1024.0);
    }
    if (last.status != 0) continue;
    std::ifstream j(out + "/footholds.json");
    const auto doc = nlohmann::json::parse(j);
    const auto points = doc.at("input").value("points", 0ul);
    const double f = std::max(median(fl), 1e-3);
    const double mf = std::max(median(mfl), 1e-3);
    std::printf(
        "%-12s %9zu %7.2f %6.2f | %6.2f %5.2f | %7.2f %5.2f | %7.2f %5.2f %5.2f | %6.0f %6.1f "
        "%6.1f\n",
        c.name.c_str(), points, f, mf, median(load), median(load) / f, median(fos), median(fos) / f,
        median(whole), median(whole) / f, median(whole) / mf, median(faults), median(rss),
        static_cast<double>(points) / median(whole) / 1e3);
    if (big) {
      const double bound = 1.5 * static_cast<double>(fileSize(c.path)) / 1048576.0 + 200.0;
      std::printf("%-12s peak RSS %.0f MB, bound 1.5 x file + 200 MB = %.0f MB: %s\n", "",
                  median(rss), bound, median(rss) <= bound ? "within" : "OVER");
    }
    if (c.name == "frame_binary") frame_rest = median(whole);
  }
  // Images: the same frame with both PNGs, the report's cost against the rest of the run.
  {
    std::vector<double> report, rest, with;
    std::vector<std::string> args{b.path};
    args.insert(args.end(), frame_args.begin(), frame_args.end());
    for (int i = 0; i < std::min(reps, quick ? 1 : 5); ++i) {
      const Run r = runOnce(self, bin, args, out);
      if (r.status != 0) {
        failed = true;
        break;
      }
      report.push_back(t(r, "report"));
      rest.push_back(t(r, "load") + t(r, "frame") + t(r, "filter") + t(r, "octomap") +
                     t(r, "slice") + t(r, "simplify") + t(r, "capture"));
      with.push_back(r.wall_ms);
    }
    if (!report.empty())
      std::printf(
          "\nimages (frame_binary, 1280x720): report %.2f ms, the rest of the run %.2f ms: "
          "ratio %.2f (target <= 1); whole with images %.2f ms, without %.2f ms\n",
          median(report), median(rest), median(report) / std::max(median(rest), 1e-3), median(with),
          frame_rest);
  }
  double load1[3] = {0, 0, 0};
  if (::getloadavg(load1, 3) > 0)
    std::printf("machine load average: %.2f %.2f %.2f\n", load1[0], load1[1], load1[2]);
  std::printf(
      "columns: floor = read(2) of the file into a fresh buffer [ms]; mmap = a fresh minimal "
      "process's pass over a read-only mapping of it, every word read [ms] (the floor of any "
      "reader that touches "
      "every point; target: whole <= 3 x mmap); load, f+o+s (frame + filter + octomap + slice) "
      "from footholds.json [ms]; whole = the process's wall time [ms]; x = / floor, xmmap = / "
      "mmap; faults = minor page faults of the run (a fault costs more on some machines than "
      "others: the figures carry over where it is cheap).\n");
  return failed ? 1 : 0;
}
