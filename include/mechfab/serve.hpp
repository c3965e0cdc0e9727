#pragma once
/// `mechfab serve` (issue 18, item 5): a local web app for people who never open a terminal.
/// One process on 127.0.0.1: a page to drop a scene on, each build run by the CLI in a child
/// process of its own with a time limit, its progress polled, and its report and files served
/// back. Uploads are size-limited and kept in a temporary folder removed at exit.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

namespace mechfab {

struct ServeOptions {
  int port = 8321;                     ///< 0: any free port (the one taken is passed to `listening`)
  std::filesystem::path cli;           ///< the mechfab executable that runs each build
  double build_time_limit_s = 180.0;   ///< each build's --time-limit-s (killed 30 s after it)
  std::size_t max_upload_bytes = 20u << 20;
  std::function<void(int port)> listening;  ///< called once the socket listens
};

/// Runs the server until it is stopped (SIGINT/SIGTERM); returns the process exit code
/// (1 when the port cannot be bound).
[[nodiscard]] int serve(const ServeOptions& options);

}  // namespace mechfab
