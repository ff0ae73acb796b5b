// Outputs appear whole or not at all: write to a temporary beside the target, then rename.
#pragma once

#include <functional>
#include <string>

namespace footholds::perception {

/// Calls `write(tmp)` for a temporary path in the target's directory (ending in `suffix`, for
/// writers that look at the extension), then renames it over `path`. If `write` returns
/// false or throws, or the rename fails, the temporary is removed and an input Error naming
/// `path` is thrown.
/// The temporary is created new first (whatever lay at its name, such as a planted link, is
/// removed, and the file is created with O_CREAT | O_EXCL | O_NOFOLLOW), so that `write` opens
/// a regular file of this process, never a link to another.
void writeViaTemporary(const std::string& path,
                       const std::function<bool(const std::string& tmp)>& write,
                       const std::string& suffix = "");

/// Creates `path` new for writing: what lies at the name is removed (a link is removed, never
/// followed), then the file is made with O_CREAT | O_EXCL | O_NOFOLLOW. Returns its open
/// descriptor, or -1 with errno set.
int createNewFile(const std::string& path);

/// Removes every temporary this process created with createNewFile and has not renamed (the
/// last 64): async-signal-safe, for a process ended by a signal.
void removeOwnTemporaries() noexcept;

}  // namespace footholds::perception
