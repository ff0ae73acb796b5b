// The footholds.profile/1 document (`footholds slice`) and the push-plane JSON block shared
// with footholds.map/1.
#pragma once

#include <string>

#include "perception/perception.h"
#include "perception/push_plane.h"
#include "terrain2d/profile.h"

namespace footholds::pipeline {

/// The footholds.profile/1 document: push plane, runs, and (extensions) input counts and
/// stage timings. Pretty-printed, trailing newline.
std::string profileJson(const perception::PushPlane& plane,
                        const perception::PerceptionResult& result, const std::string& cloud);

/// Reads the runs of a footholds.profile/1 document. `source` names it in messages.
/// @throws Error: input (malformed JSON, wrong schema or structure), usage (NaN samples...).
terrain2d::HeightProfile parseProfileJson(const std::string& text, const std::string& source);

}  // namespace footholds::pipeline
