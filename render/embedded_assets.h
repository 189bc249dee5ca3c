// Files of render/assets/page/ compiled into the library (cmake/embed_file.cmake, render/CMakeLists.txt):
// the report's index.html carries them inline, so it stays one self-contained file and the style
// and script can be edited as CSS and JavaScript rather than as C++ string literals.
#pragma once

#include <string_view>

namespace hocc::render::embedded {

/// render/assets/page/report.css: the page's style sheet (inlined in <style>).
std::string_view report_css();
/// render/assets/page/report.js: draws every chart spec of the page with vega-embed (inlined in <script>).
std::string_view report_js();
/// render/assets/page/viewer.js: the gallery's 3D viewer (inlined when the page has one; report_viewer.h).
std::string_view viewer_js();
/// render/assets/page/leaderboard.js: sorting, filtering and links of `hocc report --index` (report_index.h).
std::string_view leaderboard_js();

}  // namespace hocc::render::embedded
