#pragma once
/// Errors and diagnostics shared by every stage.
///
/// A stage returns `Result<T>`: either its output or an `Error` describing why it could not
/// produce one. User input problems are errors, never asserts or exceptions that escape.
#include <cstdint>
#include <expected>
#include <string>
#include <vector>

namespace mechfab {

/// Where in a user file something was found. `line` and `column` are 1-based; 0 = unknown.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
};

/// "file:line:col" with the parts that are known ("file", "file:line" or "").
[[nodiscard]] std::string to_string(const SourceLocation& location);

/// What kind of failure; the CLI maps these to exit codes.
enum class ErrorCode {
  BadInput,        ///< malformed, hostile, degenerate or unsupported user input (exit 1)
  BadUsage,        ///< wrong command-line use (exit 2)
  NotFabricable,   ///< the scene was read but cannot be fabricated (exit 3)
  Internal,        ///< a bug or an environment failure (exit 4)
  TimeLimit,       ///< a time limit (`--time-limit-s`, `--solver-time-s`) ran out before an answer (exit 5)
};

struct Error {
  ErrorCode code = ErrorCode::Internal;
  std::string message;
  SourceLocation location;
};

/// "file:line:col: message" (or just the message when there is no location).
[[nodiscard]] std::string to_string(const Error& error);

template <class T>
using Result = std::expected<T, Error>;

[[nodiscard]] inline std::unexpected<Error> make_error(ErrorCode code, std::string message,
                                                      SourceLocation location = {}) {
  return std::unexpected(Error{code, std::move(message), std::move(location)});
}

/// One warning: something the user should know that did not stop the stage.
struct Warning {
  std::string stage;    ///< pipeline stage that raised it ("read", "simulate", ...)
  std::string message;
  SourceLocation location;
};

/// Collects warnings; passed explicitly to the stages that raise them (no global logger).
struct Diagnostics {
  std::vector<Warning> warnings;
  void warn(std::string stage, std::string message, SourceLocation location = {}) {
    warnings.push_back({std::move(stage), std::move(message), std::move(location)});
  }
};

}  // namespace mechfab
