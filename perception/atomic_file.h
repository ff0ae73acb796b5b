// Outputs appear whole or not at all: write to a temporary beside the target, then rename.
#pragma once

#include <functional>
#include <string>

namespace footholds::perception {

/// Calls `write(tmp)` for a temporary path in the target's directory (ending in `suffix`, for
/// writers that look at the extension), then renames it over `path`. If `write` returns
/// false or throws, or the rename fails, the temporary is removed and an input Error naming
/// `path` is thrown.
void writeViaTemporary(const std::string& path,
                       const std::function<bool(const std::string& tmp)>& write,
                       const std::string& suffix = "");

}  // namespace footholds::perception
