// Output sets (writeOutputSet): two writers into one folder take turns, a failed set changes
// nothing, a set without an earlier set's optional files removes them, and only a dead
// process's temporaries of the set are cleaned.
#include "pipeline/files.h"

#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"

namespace {

using footholds::Error;
using footholds::pipeline::OutputFile;
using footholds::pipeline::writeOutputSet;

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "<missing>";
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool present(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

std::vector<std::string> entries(const std::string& dir) {
  std::vector<std::string> out;
  DIR* d = ::opendir(dir.c_str());
  while (const dirent* e = d ? ::readdir(d) : nullptr)
    if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") out.push_back(e->d_name);
  if (d) ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

class OutputSet : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/footholds_set_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }

  /// A set tagged `tag`: two images (the second only `with_b`), a table and the marker.
  static std::vector<OutputFile> set(const std::string& tag, bool with_b = true) {
    std::vector<OutputFile> f{{"a.png", tag + " a"}};
    if (with_b) f.push_back({"b.png", tag + " b " + std::string(4096, 'x')});
    f.push_back({"table", tag + " table"});
    f.push_back({"map.json", tag});
    return f;
  }
  void write(const std::string& tag, bool with_b = true) {
    writeOutputSet(dir_, set(tag, with_b), {"a.png", "b.png"});
  }

  std::string dir_;
};

TEST_F(OutputSet, WritesEveryFileAndTheMarker) {
  write("one");
  EXPECT_EQ(entries(dir_), (std::vector<std::string>{"a.png", "b.png", "map.json", "table"}));
  EXPECT_EQ(read(dir_ + "/map.json"), "one");
  EXPECT_EQ(read(dir_ + "/table"), "one table");
}

TEST_F(OutputSet, ASetWithoutAnOptionalFileRemovesTheEarlierOne) {
  write("one");
  write("two", false);
  EXPECT_FALSE(present(dir_ + "/b.png"));  // one's b.png would not belong to two's map
  EXPECT_EQ(read(dir_ + "/a.png"), "two a");
  EXPECT_EQ(read(dir_ + "/map.json"), "two");
}

TEST_F(OutputSet, AFileThatCannotBeWrittenChangesNothing) {
  write("one");
  // b.png's temporary cannot be made (a directory stands in its place): the set fails whole.
  const std::string blocker = dir_ + "/b.png.tmp." + std::to_string(::getpid());
  ASSERT_EQ(::mkdir(blocker.c_str(), 0755), 0);
  try {
    write("two");
    FAIL() << "a set whose file cannot be written must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '" + dir_ + "/b.png'"), std::string::npos)
        << e.what();
  }
  ::rmdir(blocker.c_str());
  EXPECT_EQ(entries(dir_), (std::vector<std::string>{"a.png", "b.png", "map.json", "table"}));
  for (const char* f : {"a.png", "table", "map.json"})
    EXPECT_EQ(read(dir_ + "/" + f).substr(0, 3), "one") << f;
}

TEST_F(OutputSet, ADocumentThatFailsAsItIsWrittenChangesNothing) {
  // The map is streamed into its temporary after the images are written: when making it
  // throws (a JSON library error, say), every temporary goes and the earlier set stays.
  write("one");
  std::vector<OutputFile> files = set("two");
  files.back().write = [](std::ostream& out) {
    out << "{\"half\": ";
    throw std::runtime_error("the document failed");
  };
  EXPECT_THROW(writeOutputSet(dir_, files, {"a.png", "b.png"}), std::runtime_error);
  EXPECT_EQ(entries(dir_), (std::vector<std::string>{"a.png", "b.png", "map.json", "table"}));
  EXPECT_EQ(read(dir_ + "/map.json"), "one");
  EXPECT_EQ(read(dir_ + "/a.png"), "one a");
}

TEST_F(OutputSet, OnlyADeadProcesssTemporariesOfTheSetAreCleaned) {
  // A PID that no longer runs: a child that has exited and been reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);
  const std::string dead = std::to_string(child), live = std::to_string(::getppid());
  for (const std::string& name : {"a.png.tmp." + dead, "map.json.tmp." + dead, "a.png.tmp." + live,
                                  "notes.tmp." + dead, "a.png.tmp." + dead + ".bak"})
    std::ofstream(dir_ + "/" + name) << "left";
  write("one");
  EXPECT_FALSE(present(dir_ + "/a.png.tmp." + dead));
  EXPECT_FALSE(present(dir_ + "/map.json.tmp." + dead));
  EXPECT_TRUE(present(dir_ + "/a.png.tmp." + live));           // a running process's
  EXPECT_TRUE(present(dir_ + "/notes.tmp." + dead));           // not a file of the set
  EXPECT_TRUE(present(dir_ + "/a.png.tmp." + dead + ".bak"));  // not a temporary's name
}

TEST_F(OutputSet, TwoWritersIntoOneFolderNeverMixTheirFiles) {
  // Two threads write their sets 300 times each; a third, holding the folder's lock as the
  // writers do, checks that every file present belongs to the marker's set.
  std::atomic<bool> stop{false};
  std::atomic<int> checks{0}, mixed{0};
  std::string first_mix;
  std::thread checker([&] {
    const int fd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY);
    while (!stop) {
      ::flock(fd, LOCK_EX);
      const std::string marker = read(dir_ + "/map.json");
      if (marker != "<missing>") {
        for (const char* f : {"a.png", "b.png", "table"}) {
          const std::string content = read(dir_ + "/" + f);
          const bool optional_absent = std::string(f) == "b.png" && content == "<missing>";
          if (!optional_absent && content.rfind(marker + " ", 0) != 0) {
            if (mixed++ == 0)
              first_mix = std::string(f) + " of " + content.substr(0, 8) +
                          " beside the marker of " + marker;
          }
        }
        ++checks;
      }
      ::flock(fd, LOCK_UN);
      std::this_thread::yield();
    }
    ::close(fd);
  });
  std::atomic<int> failures{0};
  auto writer = [&](const std::string& who) {
    for (int i = 0; i < 300; ++i) try {
        write(who + std::to_string(i), i % 3 != 0);
      } catch (const Error&) {
        ++failures;
      }
  };
  std::thread a(writer, "A"), b(writer, "B");
  a.join();
  b.join();
  stop = true;
  checker.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(mixed.load(), 0) << first_mix;
  EXPECT_GT(checks.load(), 0);
  for (const std::string& e : entries(dir_))
    EXPECT_EQ(e.find(".tmp."), std::string::npos) << "a temporary left: " << e;
}

TEST_F(OutputSet, AnUnusableFolderIsOneError) {
  std::ofstream(dir_ + "/file") << "x";
  EXPECT_THROW(writeOutputSet(dir_ + "/file", set("one"), {}), Error);
  EXPECT_THROW(writeOutputSet(dir_ + "/file/sub", set("one"), {}), Error);
}

}  // namespace
