// What a real slicer says of the print: PrusaSlicer's time and filament for mechanism.3mf.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "mechfab/error.hpp"

namespace mechfab {

/// PrusaSlicer's estimate for a 3MF, sliced with its default print, filament and printer
/// profiles (a fresh configuration folder: nothing of the user's) and no supports.
struct PrintEstimate {
  std::string slicer;         ///< "PrusaSlicer 2.5.0+linux-x64-GTK3", from the G-code's first line
  double print_time_s = 0.0;  ///< "estimated printing time (normal mode)"
  double filament_mm = 0.0;   ///< "filament used [mm]" (1.75 mm filament)
  double filament_cm3 = 0.0;  ///< "filament used [cm3]"
};

/// Slices `threemf` (the bytes of a 3MF) with `prusa-slicer` from the PATH in a temporary
/// folder of its own, removed afterwards, and reads the estimate from the G-code's comments.
/// TimeLimit when it runs longer than `time_limit_s` (it is then killed); Internal when it is
/// not installed, fails, or says nothing of the print. The message says which, in words.
[[nodiscard]] Result<PrintEstimate> estimate_print(std::string_view threemf, double time_limit_s);

/// "1d 2h 3m 4s" (PrusaSlicer's time format) in seconds; nullopt when it is not one.
[[nodiscard]] std::optional<double> parse_slicer_time(std::string_view text);

}  // namespace mechfab
