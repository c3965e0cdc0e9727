#pragma once
/// A point in time by which a build must end (`--time-limit-s`), passed by value in the
/// options of the stages that loop for long; each checks it cooperatively and returns
/// `ErrorCode::TimeLimit` when it has passed. No global clock state: a default-constructed
/// deadline never expires.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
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

/// How far the running stage has come, 0 to 1, for a live progress line: the stages that
/// loop for long store into it (from any of their threads), the CLI reads it. Passed by value
/// beside the deadline; copies share one value. Default-constructed: nobody listens.
struct Progress {
  std::shared_ptr<std::atomic<double>> fraction;

  [[nodiscard]] static Progress shared() { return {std::make_shared<std::atomic<double>>(0.0)}; }
  void set(double f) const {
    if (fraction) fraction->store(std::clamp(f, 0.0, 1.0), std::memory_order_relaxed);
  }
  /// The larger of `f` and what is stored (for threads that finish out of order).
  void raise(double f) const {
    if (!fraction) return;
    f = std::clamp(f, 0.0, 1.0);
    for (double now = fraction->load(std::memory_order_relaxed);
         now < f && !fraction->compare_exchange_weak(now, f, std::memory_order_relaxed);) {
    }
  }
  [[nodiscard]] double get() const { return fraction ? fraction->load(std::memory_order_relaxed) : 0.0; }
};

}  // namespace mechfab
