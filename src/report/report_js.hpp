#pragma once
// The third-party JavaScript of the report, embedded at build time by
// cmake/embed_report_js.cmake from report/node_modules (npm ci of report/package-lock.json)
// into a generated source in the build folder. Nothing of it is kept in git.
#include <span>
#include <string_view>

namespace mechfab::report_js {

/// three.js' build/three.min.js, in pieces (no string literal over 64 KiB) to concatenate.
/// Checked at build time to hold no "</script" and no "<!--", so it can be inlined in a
/// classic <script> element as is.
std::span<const std::string_view> three_js();
/// three.js' examples/js/controls/OrbitControls.js (a classic script over the THREE global).
std::span<const std::string_view> orbit_controls_js();
/// The three package's version, e.g. "0.147.0".
std::string_view three_version();

}  // namespace mechfab::report_js
