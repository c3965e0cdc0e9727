// What a real slicer says of the print: PrusaSlicer's time and filament for mechanism.3mf.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "mechfab/error.hpp"

namespace mechfab {

/// PrusaSlicer's estimate for a 3MF, sliced with its default print, filament and printer
/// profiles (a fresh configuration folder: nothing of the user's), with or without the
/// supports it generates where it finds overhangs (`support_material`, automatic).
struct PrintEstimate {
  std::string slicer;         ///< "PrusaSlicer 2.5.0+linux-x64-GTK3", from the G-code's first line
  bool supports = false;      ///< sliced with supports
  double print_time_s = 0.0;  ///< "estimated printing time (normal mode)"
  double filament_mm = 0.0;   ///< "filament used [mm]" (1.75 mm filament)
  double filament_cm3 = 0.0;  ///< "filament used [cm3]"
  /// Of that filament, what the supports and their interface layers take (issue 19, item 3):
  /// what is thrown away, and what has to be broken out of the mechanism.
  double support_filament_mm = 0.0;
  double support_cm3 = 0.0;
};

/// Slices `threemf` (the bytes of a 3MF) with `prusa-slicer` from the PATH in a temporary
/// folder of its own, removed afterwards, and reads the estimate from the G-code's comments
/// and its moves. TimeLimit when it runs longer than `time_limit_s` (it is then killed);
/// Internal when it is not installed, fails, or says nothing of the print. The message
/// says which, in words.
[[nodiscard]] Result<PrintEstimate> estimate_print(std::string_view threemf, double time_limit_s, bool supports);

/// The filament (mm of its length) that a G-code's extruding moves feed, by PrusaSlicer's
/// extrusion role (its `;TYPE:` comments: "Perimeter", "Support material", ...). Absolute
/// (M82) and relative (M83) extrusion and `G92 E` resets are followed; moves of the
/// extruder alone (retracting, priming) are not counted. Moves before the first role count
/// under "". The roles sum to the slicer's "filament used".
[[nodiscard]] std::map<std::string, double> filament_by_role_mm(std::string_view gcode);

/// "1d 2h 3m 4s" (PrusaSlicer's time format) in seconds; nullopt when it is not one.
[[nodiscard]] std::optional<double> parse_slicer_time(std::string_view text);

}  // namespace mechfab
