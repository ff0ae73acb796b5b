// `footholds batch` through the binary: mixed good and bad rows, resume after kill -9, shards.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "test_support.h"

namespace {

using footholds::testing::absentOrEmpty;
using footholds::testing::exists;
using footholds::testing::makeTempDir;
using footholds::testing::removeTree;
using footholds::testing::runFootholds;
using footholds::testing::slurp;

using nlohmann::json;

const std::string kStairs = std::string(FOOTHOLDS_REAL_DATA) + "/ori_entrance_stairs_06.pcd";
const std::string kStairsRow = kStairs + ",1.6,0.85,1.5,1.2,0,0,-0.029,-0.006,0.988";

std::vector<std::vector<std::string>> readCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f(1);
    bool q = false;
    for (char c : line) {
      if (c == '"')
        q = !q;
      else if (c == ',' && !q)
        f.emplace_back();
      else
        f.back() += c;
    }
    rows.push_back(f);
  }
  return rows;
}

class Batch : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = makeTempDir("footholds_batch_"); }
  void TearDown() override { removeTree(dir_); }
  int cli(const std::string& args, std::string* err = nullptr) {
    const footholds::testing::CliRun r = runFootholds(args, dir_);
    if (err) *err = r.err;
    return r.code;
  }

  std::string manifest(const std::vector<std::string>& rows) {
    const std::string p = dir_ + "/manifest.csv";
    std::ofstream m(p);
    m << "name,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,origin_x,origin_y,origin_z\n";
    for (const std::string& r : rows) m << r << "\n";
    return p;
  }
  /// A run folder holds what `footholds run` writes, whole.
  static void expectComplete(const std::string& run) {
    const json m = json::parse(slurp(run + "/footholds.json"));
    EXPECT_EQ(m["schema"], "footholds.map/1") << run;
    EXPECT_FALSE(cv::imread(run + "/report.png").empty()) << run;
    EXPECT_FALSE(cv::imread(run + "/topdown.png").empty()) << run;
  }
  std::string dir_;
};

TEST_F(Batch, OneBadRunNeverStopsTheOthers) {
  const std::string m = manifest({"good1," + kStairsRow, "missing,/no/such.pcd,0,0,1,1,0,0,,,",
                                  "still," + kStairs + ",1.6,0.85,1.5,0,0,0,,,",  // no direction
                                  "good2," + kStairs + ",2.0,0.85,1.5,1.5,0,0,,,"});
  std::string err;
  EXPECT_EQ(cli("batch " + m + " --out " + dir_ + "/out -j 2", &err), 4) << err;
  const auto csv = readCsv(dir_ + "/out/summary.csv");
  ASSERT_EQ(csv.size(), 5u);
  EXPECT_EQ(csv[0][0], "run");
  EXPECT_EQ(csv[1][0], "good1");
  EXPECT_EQ(csv[1][1], "ok");
  EXPECT_EQ(csv[2][1], "failed");
  EXPECT_NE(csv[2][2].find("such.pcd"), std::string::npos);
  EXPECT_EQ(csv[3][1], "failed");
  EXPECT_NE(csv[3][2].find("--direction"), std::string::npos);
  EXPECT_EQ(csv[4][1], "ok");
  expectComplete(dir_ + "/out/good1");
  expectComplete(dir_ + "/out/good2");
  EXPECT_FALSE(exists(dir_ + "/out/missing"));
  // The feasible count in the summary is the run's own.
  const json g = json::parse(slurp(dir_ + "/out/good1/footholds.json"));
  EXPECT_EQ(std::stoi(csv[1][3]), g["capture"]["summary"]["feasible"].get<int>());
  const std::string index = slurp(dir_ + "/out/index.html");
  EXPECT_NE(index.find("good1/report.png"), std::string::npos);
  EXPECT_NE(index.find("good2/topdown.png"), std::string::npos);
  EXPECT_NE(index.find("such.pcd"), std::string::npos);  // the error is shown
  EXPECT_NE(err.find("footholds: batch: 4 runs: 2 ok"), std::string::npos) << err;
}

TEST_F(Batch, WorkerProcessesGiveWhatThreadsGiveAndACrashFailsOneRun) {
  const std::vector<std::string> rows = {"good1," + kStairsRow,
                                         "missing,/no/such.pcd,0,0,1,1,0,0,,,",
                                         "good2," + kStairs + ",2.0,0.85,1.5,1.5,0,0,,,",
                                         "good3," + kStairs + ",1.8,0.85,1.5,1.2,0,0,,,"};
  std::string err;
  EXPECT_EQ(cli("batch " + manifest(rows) + " --out " + dir_ + "/t -j 2 -q", &err), 4) << err;
  EXPECT_EQ(cli("batch " + manifest(rows) + " --out " + dir_ + "/p -j 2 --processes -q", &err), 4)
      << err;
  auto noTimes = [](std::vector<std::vector<std::string>> csv) {
    for (auto& r : csv) r.erase(r.begin() + 5);  // time_ms
    return csv;
  };
  EXPECT_EQ(noTimes(readCsv(dir_ + "/p/summary.csv")), noTimes(readCsv(dir_ + "/t/summary.csv")));
  for (const char* run : {"good1", "good2", "good3"}) {
    expectComplete(dir_ + "/p/" + run);
    EXPECT_EQ(slurp(dir_ + "/p/" + run + "/report.png"), slurp(dir_ + "/t/" + run + "/report.png"));
  }

  // A run that takes its worker down (here: killed while it waits to read its config, a
  // FIFO nobody writes) fails alone: the other worker runs the other rows.
  const std::string fifo = dir_ + "/stuck.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string m = dir_ + "/stuck.csv";
  std::ofstream(m) << "name,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,config\n"
                   << "stuck," << kStairs << ",1.6,0.85,1.5,1.2,0,0," << fifo << "\n"
                   << "good1," << kStairs << ",1.6,0.85,1.5,1.2,0,0,\n"
                   << "good2," << kStairs << ",2.0,0.85,1.5,1.5,0,0,\n";
  const pid_t batch = ::fork();
  if (batch == 0) {
    const std::string cmd = std::string(FOOTHOLDS_CLI) + " batch " + m + " --out " + dir_ +
                            "/k -j 2 --processes -q 2>" + dir_ + "/k.err";
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Once both good runs are written, the one worker left is the stuck one.
  bool written = false;
  for (int i = 0; i < 400 && !written; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    written = exists(dir_ + "/k/good1/footholds.json") && exists(dir_ + "/k/good2/footholds.json");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the other worker exits
  std::istringstream kids(
      slurp("/proc/" + std::to_string(batch) + "/task/" + std::to_string(batch) + "/children"));
  pid_t stuck = -1;
  for (pid_t k; kids >> k;) ::kill(k, SIGKILL), stuck = k;
  if (!written) ::kill(batch, SIGKILL);
  ASSERT_TRUE(written) << "the good runs were not written";
  EXPECT_GT(stuck, 0) << "no worker left";
  int status = 0;
  ASSERT_EQ(::waitpid(batch, &status, 0), batch);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 4) << slurp(dir_ + "/k.err");
  const auto csv = readCsv(dir_ + "/k/summary.csv");
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv[1][0], "stuck");
  EXPECT_EQ(csv[1][1], "failed");
  EXPECT_NE(csv[1][2].find("the worker process died (signal 9)"), std::string::npos) << csv[1][2];
  EXPECT_EQ(csv[2][1], "ok");
  EXPECT_EQ(csv[3][1], "ok");
  expectComplete(dir_ + "/k/good1");
  expectComplete(dir_ + "/k/good2");
}

/// Every file under `dir` whose name holds ".tmp." (a temporary left behind).
std::vector<std::string> temporariesUnder(const std::string& dir) {
  std::vector<std::string> out;
  const std::string cmd = "find '" + dir + "' -name '*.tmp.*' 2>/dev/null > '" + dir + ".tmps'";
  if (std::system(cmd.c_str()) == 0) {
    std::istringstream in(slurp(dir + ".tmps"));
    for (std::string l; std::getline(in, l);) out.push_back(l);
  }
  return out;
}

TEST_F(Batch, ATermSignalToAProcessesBatchEndsItsWorkers) {
  // Many rows, two worker processes; SIGTERM to the batch while they run: no run folder is
  // written after it ended, and no temporary is left.
  std::vector<std::string> rows;
  for (int i = 0; i < 16; ++i)
    rows.push_back("r" + std::to_string(i) + "," + kStairs + ",1.6,0.85,1.5," +
                   std::to_string(0.8 + 0.05 * i) + ",0,0,-0.029,-0.006,0.988");
  const std::string m = manifest(rows), out = dir_ + "/term";
  const pid_t batch = ::fork();
  if (batch == 0) {
    const std::string cmd =
        std::string(FOOTHOLDS_CLI) + " batch " + m + " --out " + out + " -j 2 --processes -q";
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd + " 2>/dev/null").c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Once a run is written the workers are busy: end the batch.
  bool started = false;
  for (int i = 0; i < 400 && !started; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    started = exists(out + "/r0/footholds.json") || exists(out + "/r1/footholds.json");
  }
  ASSERT_TRUE(started);
  std::istringstream kids(
      slurp("/proc/" + std::to_string(batch) + "/task/" + std::to_string(batch) + "/children"));
  std::vector<pid_t> workers;
  for (pid_t k; kids >> k;) workers.push_back(k);
  ASSERT_EQ(::kill(batch, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(batch, &status, 0), batch);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  // Its workers are gone soon after (they are not our children: poll their /proc entries).
  for (int i = 0; i < 100; ++i) {
    bool alive = false;
    for (pid_t w : workers)
      alive = alive || (::kill(w, 0) == 0 && exists("/proc/" + std::to_string(w)));
    if (!alive) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::size_t folders = 0;
  for (int i = 0; i < 16; ++i) folders += exists(out + "/r" + std::to_string(i)) ? 1 : 0;
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // a straggler would write now
  std::size_t later = 0;
  for (int i = 0; i < 16; ++i) later += exists(out + "/r" + std::to_string(i)) ? 1 : 0;
  EXPECT_EQ(later, folders) << "a worker went on writing after the batch ended";
  EXPECT_LT(folders, 16u) << "the batch had finished before the signal: the test did not test";
  const std::vector<std::string> left = temporariesUnder(out);
  EXPECT_TRUE(left.empty()) << left.front();
}

TEST_F(Batch, ResumeAfterKill9CompletesEveryRun) {
  std::vector<std::string> rows;
  for (int i = 0; i < 8; ++i) rows.push_back("r" + std::to_string(i) + "," + kStairsRow);
  const std::string m = manifest(rows);
  const std::string out = dir_ + "/out";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl(FOOTHOLDS_CLI, FOOTHOLDS_CLI, "batch", m.c_str(), "--out", out.c_str(), "-j", "1", "-q",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill it as soon as the first runs are done, in the middle of the others.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(180);
  while (!exists(out + "/r1/footholds.json") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the batch finished before it was killed";
  EXPECT_FALSE(exists(out + "/r7/footholds.json"));
  std::string err;
  ASSERT_EQ(cli("batch " + m + " --out " + out + " --resume", &err), 0) << err;
  const auto csv = readCsv(out + "/summary.csv");
  ASSERT_EQ(csv.size(), 9u);
  int resumed = 0;
  for (std::size_t i = 1; i < csv.size(); ++i) {
    EXPECT_TRUE(csv[i][1] == "ok" || csv[i][1] == "resumed") << csv[i][1];
    resumed += csv[i][1] == "resumed";
    expectComplete(out + "/" + csv[i][0]);
    // No temporary file survives.
    EXPECT_EQ(std::system(("ls '" + out + "/" + csv[i][0] + "' | grep -q tmp").c_str()) == 0,
              false);
  }
  EXPECT_GE(resumed, 2);
}

TEST_F(Batch, TwoResumesOfOneFolderAtOnceLeaveEveryRunWhole) {
  std::vector<std::string> rows;
  for (int i = 0; i < 8; ++i)
    rows.push_back("r" + std::to_string(i) + "," + kStairs + ",1.6,0.85,1.5," +
                   std::to_string(0.8 + 0.05 * i) + ",0,0,-0.029,-0.006,0.988");
  const std::string m = manifest(rows);
  // Eight times: the old code lost a run's files in 2 of 5 such races.
  for (int attempt = 0; attempt < 8; ++attempt) {
    const std::string out = dir_ + "/race" + std::to_string(attempt);
    std::vector<pid_t> pids;
    for (int b = 0; b < 2; ++b) {
      const pid_t p = ::fork();
      if (p == 0) {
        const std::string cmd = std::string(FOOTHOLDS_CLI) + " batch " + m + " --out " + out +
                                " --resume -j 2 -q 2>" + out + ".err" + std::to_string(b);
        ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
      }
      pids.push_back(p);
    }
    for (pid_t p : pids) {
      int status = 0;
      ASSERT_EQ(::waitpid(p, &status, 0), p);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
          << "attempt " << attempt << ": " << slurp(out + ".err0") << slurp(out + ".err1");
    }
    for (int i = 0; i < 8; ++i) expectComplete(out + "/r" + std::to_string(i));
    const auto csv = readCsv(out + "/summary.csv");
    ASSERT_EQ(csv.size(), 9u);
    std::set<std::string> runs;
    for (std::size_t r = 1; r < csv.size(); ++r) runs.insert(csv[r][0]);
    EXPECT_EQ(runs.size(), 8u);  // every row once
  }
}

TEST_F(Batch, ShardsCoverEveryRunExactlyOnce) {
  std::vector<std::string> rows;
  for (int i = 0; i < 7; ++i)
    rows.push_back("," + kStairs + ",1.6,0.85,1.5," + std::to_string(0.8 + 0.1 * i) + ",0,0,,,");
  const std::string m = manifest(rows);
  std::multiset<std::string> seen;
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(cli("batch " + m + " --out " + dir_ + "/out -q --shard " + std::to_string(k) + "/3"),
              0);
    const auto csv = readCsv(dir_ + "/out/summary-" + std::to_string(k) + "-of-3.csv");
    for (std::size_t i = 1; i < csv.size(); ++i) seen.insert(csv[i][0]);
  }
  ASSERT_EQ(seen.size(), 7u);
  for (int i = 0; i < 7; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "run-%04d", i);
    EXPECT_EQ(seen.count(id), 1u) << id;
    expectComplete(dir_ + "/out/" + id);
  }
}

TEST_F(Batch, MergeCombinesTheShardsAsTheUnshardedBatchWritesThem) {
  std::vector<std::string> rows;
  for (int i = 0; i < 7; ++i)
    rows.push_back("," + (i == 3 ? std::string("/no/such.pcd") : kStairs) + ",1.6,0.85,1.5," +
                   std::to_string(0.8 + 0.1 * i) + ",0,0,,,");
  const std::string m = manifest(rows);
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(cli("batch " + m + " --out " + dir_ + "/out -q --no-images --shard " +
                  std::to_string(k) + "/3"),
              4 * (k == 0));  // row 3 is in shard 0
  EXPECT_EQ(cli("batch " + m + " --out " + dir_ + "/whole -q --no-images"), 4);
  std::string err;
  EXPECT_EQ(cli("batch " + m + " --out " + dir_ + "/out --merge", &err), 4) << err;
  EXPECT_NE(err.find("footholds: batch --merge: 7 runs: 6 ok, 0 already complete, 1 failed"),
            std::string::npos)
      << err;
  auto noTimes = [](std::vector<std::vector<std::string>> csv) {
    for (auto& r : csv) r.erase(r.begin() + 5);  // time_ms
    return csv;
  };
  EXPECT_EQ(noTimes(readCsv(dir_ + "/out/summary.csv")),
            noTimes(readCsv(dir_ + "/whole/summary.csv")));
  EXPECT_EQ(slurp(dir_ + "/out/index.html"), slurp(dir_ + "/whole/index.html"));

  // What cannot be merged is one error line (exit 3), and no summary is written.
  std::remove((dir_ + "/out/summary.csv").c_str());
  std::remove((dir_ + "/out/summary-1-of-3.csv").c_str());
  EXPECT_EQ(cli("batch " + m + " --out " + dir_ + "/out --merge", &err), 3);
  EXPECT_EQ(err, "footholds: error: batch --merge: shard 1 of 3 is missing (no " + dir_ +
                     "/out/summary-1-of-3.csv)\n");
  EXPECT_FALSE(exists(dir_ + "/out/summary.csv"));
  std::ofstream(dir_ + "/out/summary-1-of-3.csv")
      << slurp(dir_ + "/out/summary-0-of-3.csv");  // shard 0's rows again
  EXPECT_EQ(cli("batch " + m + " --out " + dir_ + "/out --merge", &err), 3);
  EXPECT_NE(err.find("is missing from shard 1 of 3"), std::string::npos) << err;
  EXPECT_EQ(cli("batch " + manifest({rows[0]}) + " --out " + dir_ + "/out --merge", &err), 3);
  EXPECT_NE(err.find("not in the manifest"), std::string::npos) << err;
  EXPECT_EQ(cli("batch " + m + " --out " + dir_ + "/whole --merge", &err), 3);
  EXPECT_NE(err.find("no shard summaries"), std::string::npos) << err;
  EXPECT_EQ(cli("batch " + m + " --out " + dir_ + "/out --merge --shard 0/3", &err), 2);
  EXPECT_NE(err.find("takes no --shard"), std::string::npos) << err;
}

TEST_F(Batch, MergeNeutralisesFormulasAndRefusesNonFiniteCells) {
  const std::string m = manifest({"a," + kStairsRow, "b," + kStairsRow});
  const std::string out = dir_ + "/out";
  ASSERT_EQ(std::system(("mkdir -p " + out).c_str()), 0);
  const std::string header =
      "run,status,error,feasible,candidates,time_ms,stamp,com_x,com_y,com_z,vel_x,vel_y,vel_z\n";
  // An edited shard: an error cell that is a formula.
  std::ofstream(out + "/summary-0-of-1.csv")
      << header << "a,ok,,3,10,5.0,,1.6,0.85,1.5,1.2,0,0\n"
      << "b,failed,\"=HYPERLINK(\"\"http://x\"\",\"\"y\"\")\",0,0,,,,,,,,\n";
  std::string err;
  EXPECT_EQ(cli("batch " + m + " --out " + out + " --merge", &err), 4) << err;
  const auto csv = readCsv(out + "/summary.csv");
  ASSERT_EQ(csv.size(), 3u);
  EXPECT_EQ(csv[2][2].rfind("'=HYPERLINK", 0), 0u) << csv[2][2];
  // Merging the merged file's own cells again keeps them as they are.
  std::rename((out + "/summary.csv").c_str(), (out + "/summary-0-of-1.csv").c_str());
  EXPECT_EQ(cli("batch " + m + " --out " + out + " --merge", &err), 4) << err;
  EXPECT_EQ(readCsv(out + "/summary.csv")[2][2], csv[2][2]);
  // nan and inf are no numbers of a batch: one error line, exit 3.
  for (const char* cell : {"nan", "inf", "-inf"}) {
    std::remove((out + "/summary.csv").c_str());
    std::ofstream(out + "/summary-0-of-1.csv")
        << header << "a,ok,,3,10," << cell << ",,1.6,0.85,1.5,1.2,0,0\n"
        << "b,ok,,3,10,5.0,,1.6,0.85," << cell << ",1.2,0,0\n";
    EXPECT_EQ(cli("batch " + m + " --out " + out + " --merge", &err), 3) << cell;
    EXPECT_NE(err.find("not finite"), std::string::npos) << err;
    EXPECT_FALSE(exists(out + "/summary.csv"));
  }
}

TEST_F(Batch, NamesAreFoldersNotFormulasLinksOrTheBatchsOwnFiles) {
  std::string err;
  const std::string header = "name,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,topic\n";
  const std::string good = "," + kStairs + ",1.6,0.85,1.5,1.2,0,0,\n";
  for (const auto& [name, why] : std::vector<std::pair<std::string, std::string>>{
           {"summary.csv", "ends in .csv or .html"},
           {"index-0-of-2.html", "ends in .csv or .html"},
           {"=2+5", "reads as a formula"},
           {"+1", "reads as a formula"},
           {"-x", "reads as a formula"},
           {"@x", "reads as a formula"},
           {".hidden", "not a plain folder name"},
           {"a/b", "not a plain folder name"}}) {
    std::ofstream(dir_ + "/n.csv") << header << name << good;
    EXPECT_EQ(cli("batch " + dir_ + "/n.csv --out " + dir_ + "/o -q", &err), 2) << name;
    EXPECT_NE(err.find(why), std::string::npos) << name << ": " << err;
    EXPECT_EQ(err.find('\n'), err.size() - 1) << err;
    EXPECT_FALSE(exists(dir_ + "/o/summary.csv")) << name;
  }
  // A recording row's runs (NAME-msg-NNNN) may not take an explicit row's name.
  const std::string walk = std::string(FOOTHOLDS_SOURCE_DIR) + "/datasets/ros2/walk_zstd.mcap";
  std::ofstream(dir_ + "/n.csv") << header << "scan," << walk
                                 << ",0.4,0,1.0,1.2,0,0,/camera/points\n"
                                 << "scan-msg-0001" << good;
  EXPECT_EQ(cli("batch " + dir_ + "/n.csv --out " + dir_ + "/o -q", &err), 2);
  EXPECT_NE(err.find("the name 'scan-msg-0001' is used twice (also by line 2"), std::string::npos)
      << err;
  // A name like a URL scheme is accepted, and its links stay relative paths.
  std::ofstream(dir_ + "/n.csv") << header << "javascript:alert(document.domain)" << good;
  EXPECT_EQ(cli("batch " + dir_ + "/n.csv --out " + dir_ + "/o -q --no-images", &err), 0) << err;
  const std::string index = slurp(dir_ + "/o/index.html");
  EXPECT_NE(index.find("href=\"./javascript%3Aalert%28document.domain%29/footholds.json\""),
            std::string::npos)
      << index;
  EXPECT_EQ(index.find("href=\"javascript:"), std::string::npos);
  // Every path segment of a link is percent-encoded: '#' is no fragment, '?' no query, and
  // "%2e%2e" no "..".
  std::ofstream(dir_ + "/n.csv") << header << "run#1" << good << "q?x=1" << good << "%2e%2e"
                                 << good;
  EXPECT_EQ(cli("batch " + dir_ + "/n.csv --out " + dir_ + "/u -q --no-images", &err), 0) << err;
  const std::string links = slurp(dir_ + "/u/index.html");
  for (const char* want :
       {"href=\"./run%231/footholds.json\"", "href=\"./q%3Fx%3D1/footholds.json\"",
        "href=\"./%252e%252e/footholds.json\""})
    EXPECT_NE(links.find(want), std::string::npos) << want << "\n" << links;
  EXPECT_TRUE(exists(dir_ + "/u/%2e%2e/footholds.json"));
  // A cloud that is a link to another file: its bytes are never shown.
  ASSERT_EQ(::symlink("/etc/passwd", (dir_ + "/pw.pcd").c_str()), 0);
  std::ofstream(dir_ + "/n.csv") << header << "pw," << dir_ << "/pw.pcd,0,0,1,1,0,0,\n";
  EXPECT_EQ(cli("batch " + dir_ + "/n.csv --out " + dir_ + "/p -q", &err), 4) << err;
  const std::string summary = slurp(dir_ + "/p/summary.csv");
  EXPECT_NE(summary.find("not a PCD file (line 1 is not a PCD header line)"), std::string::npos)
      << summary;
  EXPECT_EQ(summary.find("root"), std::string::npos) << summary;
}

TEST_F(Batch, AByteOrderMarkIsReadAndResumeRedoesRunsWhoseInputsChanged) {
  const std::string copy = dir_ + "/stairs.pcd";
  ASSERT_EQ(std::system(("cp " + kStairs + " " + copy).c_str()), 0);
  const std::string m = dir_ + "/bom.csv";
  auto write = [&](const std::string& vel) {
    std::ofstream(m) << "\xEF\xBB\xBFname,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z\n"
                     << "a," << copy << ",1.6,0.85,1.5," << vel << ",0,0\n"
                     << "b," << kStairs << ",1.8,0.85,1.5,1.2,0,0\n";
  };
  write("1.2");
  std::string err;
  ASSERT_EQ(cli("batch " + m + " --out " + dir_ + "/o --no-images -q", &err), 0) << err;
  auto statuses = [&] {
    const auto csv = readCsv(dir_ + "/o/summary.csv");
    return csv.size() == 3 ? csv[1][1] + " " + csv[2][1] : std::string("?");
  };
  EXPECT_EQ(cli("batch " + m + " --out " + dir_ + "/o --no-images -q --resume", &err), 0) << err;
  EXPECT_EQ(statuses(), "resumed resumed");
  // The row's cells changed: run a is done again, b is still complete.
  write("1.5");
  EXPECT_EQ(cli("batch " + m + " --out " + dir_ + "/o --no-images -q --resume", &err), 0) << err;
  EXPECT_EQ(statuses(), "ok resumed");
  const json a = json::parse(slurp(dir_ + "/o/a/footholds.json"));
  EXPECT_DOUBLE_EQ(a["push_plane"]["velocity"][0].get<double>(), 1.5);
  // Its cloud changed (rewritten, a newer modification time): done again.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(
      std::system(("cp " + kStairs + " " + copy + ".new && mv " + copy + ".new " + copy).c_str()),
      0);
  EXPECT_EQ(cli("batch " + m + " --out " + dir_ + "/o --no-images -q --resume", &err), 0) << err;
  EXPECT_EQ(statuses(), "ok resumed");
}

TEST_F(Batch, SwingColumnsGiveEachRowItsSwing) {
  // A row with a fixed swing time and one with the law and a stance foot: each run's map is
  // the `footholds run` of the same flags.
  const std::string m = dir_ + "/swing.csv";
  std::ofstream(m) << "name,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,origin_x,origin_y,origin_z,"
                      "swing_time,swing_max_speed,swing_min_time,swing_model,stance_x,stance_y,"
                      "stance_z\n"
                   << "fixed," << kStairsRow << ",0.3,,,lip,,,\n"
                   << "law," << kStairsRow << ",,3,0.2,,1.6,0.85,0.6\n"
                   << "none," << kStairsRow << ",,,,,,,\n";
  std::string err;
  ASSERT_EQ(cli("batch " + m + " --out " + dir_ + "/out --no-images -q", &err), 0) << err;
  const json f = json::parse(slurp(dir_ + "/out/fixed/footholds.json"));
  EXPECT_EQ(f["capture"]["swing"]["model"], "lip");
  EXPECT_DOUBLE_EQ(f["capture"]["swing"]["time"].get<double>(), 0.3);
  const json l = json::parse(slurp(dir_ + "/out/law/footholds.json"));
  EXPECT_DOUBLE_EQ(l["capture"]["swing"]["max_speed"].get<double>(), 3.0);
  EXPECT_NEAR(l["capture"]["swing"]["stance"][1].get<double>(), 0.6, 1e-12);
  const json n = json::parse(slurp(dir_ + "/out/none/footholds.json"));
  EXPECT_FALSE(n["capture"].contains("swing"));
  // Both a time and a speed, or an unknown model: the manifest's line is named.
  std::ofstream(dir_ + "/bad.csv")
      << "cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,swing_time,swing_max_speed\n"
      << "x.pcd,0,0,1,1,0,0,0.3,2\n";
  EXPECT_EQ(cli("batch " + dir_ + "/bad.csv --out " + dir_ + "/o2", &err), 2);
  EXPECT_NE(err.find("bad.csv:2: columns 'swing_time' and 'swing_max_speed'"), std::string::npos)
      << err;
  std::ofstream(dir_ + "/bad2.csv") << "cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,swing_model\n"
                                    << "x.pcd,0,0,1,1,0,0,spring\n";
  EXPECT_EQ(cli("batch " + dir_ + "/bad2.csv --out " + dir_ + "/o3", &err), 2);
  EXPECT_NE(err.find("column 'swing_model'"), std::string::npos) << err;
}

TEST_F(Batch, ManifestErrorsNameTheLine) {
  std::string err;
  std::ofstream(dir_ + "/a.csv") << "cloud,com_x,com_y,com_z,vel_x,vel_y,speed\n";
  EXPECT_EQ(cli("batch " + dir_ + "/a.csv --out " + dir_ + "/o", &err), 2);
  EXPECT_NE(err.find("a.csv:1: unknown column 'speed'"), std::string::npos) << err;
  std::ofstream(dir_ + "/b.csv")
      << "cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z\nx.pcd,0,0,one,1,0,0\n";
  EXPECT_EQ(cli("batch " + dir_ + "/b.csv --out " + dir_ + "/o", &err), 2);
  EXPECT_NE(err.find("b.csv:2: column 'com_z' must be a number (got 'one')"), std::string::npos)
      << err;
  std::ofstream(dir_ + "/c.csv")
      << "cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z\nx.pcd,0,0,1,1,0,0\n";
  EXPECT_EQ(cli("batch " + dir_ + "/c.csv --out " + dir_ + "/o --shard 3/3", &err), 2);
  EXPECT_NE(err.find("--shard"), std::string::npos);
  // Numbers that overflow an int, signs, spaces, extra text: usage errors, not wrapped shards,
  // and before the manifest is read.
  for (const char* bad : {"1/4294967299", "0/99999999999", "4294967296/4294967297", "-1/3", "+1/3",
                          "1/ 3", "1/3x", "1/0", "/3", "1/"}) {
    EXPECT_EQ(cli("batch " + dir_ + "/none.csv --out " + dir_ + "/o --shard '" + bad + "'", &err),
              2)
        << bad;
    EXPECT_EQ(err.rfind("footholds: error: --shard expects K/N", 0), 0u) << bad << ": " << err;
  }
  EXPECT_EQ(cli("batch " + dir_ + "/none.csv --out " + dir_ + "/o", &err), 3);
}

}  // namespace
