// Internal: atlas.html, the page on which a person explores an atlas (docs/INTERFACES.md,
// `footholds atlas`): one self-contained HTML file (inline SVG, a small inline script, the
// data inline as JSON; nothing loaded from anywhere). The top view of the mapped area with a
// direction dial and a speed slider; the picked push's feasible footholds (red) and infeasible
// capture points (blue) over it, its push plane's terrain profile beside it, the numbers on
// hover. No OpenCV: the height map under the top view is a small grey PNG made here.
#pragma once

#include <ostream>
#include <string>

namespace footholds::pipeline {

struct Atlas;
struct AtlasRequest;

/// The page's data schema (the JSON in its <script type="application/json" id="atlas-data">).
inline constexpr const char* kAtlasPageSchema = "footholds.atlas_page/1";

/// Writes atlas.html for the atlas to `out`, one push's data at a time.
void writeAtlasPage(std::ostream& out, const AtlasRequest& request, const Atlas& atlas);

/// The whole page as a string (writeAtlasPage's bytes).
std::string atlasPage(const AtlasRequest& request, const Atlas& atlas);

/// JSON text made safe inside an HTML <script> element and as JavaScript source: every `<`,
/// `>`, `&`, U+2028 and U+2029 written as a \u escape. They only occur inside strings, so the
/// text is the same JSON value; no string can close the element or open markup.
std::string scriptSafeJson(const std::string& json);

}  // namespace footholds::pipeline
