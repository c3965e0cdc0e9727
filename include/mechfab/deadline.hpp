#pragma once
/// A point in time by which a build must end (`--time-limit-s`), passed by value in the
/// options of the stages that loop for long; each checks it cooperatively and returns
/// `ErrorCode::TimeLimit` when it has passed. No global clock state: a default-constructed
/// deadline never expires.
#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>

namespace mechfab {

struct Deadline {
  using Clock = std::chrono::steady_clock;
  std::optional<Clock::time_point> at;  ///< empty: no limit

  /// `seconds` from now (a non-positive or non-finite value: no limit).
  [[nodiscard]] static Deadline after(double seconds) {
    Deadline d;
    if (seconds > 0 && seconds < 1e9)
      d.at = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    return d;
  }
  [[nodiscard]] bool expired() const { return at && Clock::now() >= *at; }
  /// Seconds left (0 once passed; +inf without a limit).
  [[nodiscard]] double remaining_s() const {
    if (!at) return std::numeric_limits<double>::infinity();
    return std::max(0.0, std::chrono::duration<double>(*at - Clock::now()).count());
  }
};

}  // namespace mechfab
