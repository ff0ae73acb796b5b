// Which paths name recordings of messages (header-only, C++ standard library only): shared by
// the loaders and the command line, which picks its cloud module and per-message runs by it.
#pragma once

#include <cctype>
#include <filesystem>
#include <string>

namespace footholds {

/// ASCII lower case.
inline std::string lowerCase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// The extension in lower case, with its dot (".bag"), as the loaders read extensions.
inline std::string lowerExtension(const std::string& path) {
  return lowerCase(std::filesystem::path(path).extension().string());
}

/// A ROS 1 bag: ends in .bag, in any case.
inline bool isRos1Bag(const std::string& path) { return lowerExtension(path) == ".bag"; }

/// A ROS 2 recording: an .mcap or .db3 file, a rosbag2 folder (with a metadata.yaml), or that
/// metadata.yaml.
inline bool isRos2Recording(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string e = lowerExtension(path);
  if (e == ".mcap" || e == ".db3") return true;
  if (fs::path(path).filename() == "metadata.yaml") return true;
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::exists(fs::path(path) / "metadata.yaml", ec);
}

/// Either: a file of messages read by topic (--topic, --time, one run per message).
inline bool isRecording(const std::string& path) {
  return isRos1Bag(path) || isRos2Recording(path);
}

}  // namespace footholds
