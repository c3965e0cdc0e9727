// PrusaSlicer as a child process: the 3MF in, the G-code's estimate comments out.
#include "mechfab/print_estimate.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include <fmt/format.h>

extern char** environ;

namespace mechfab {

namespace fs = std::filesystem;

std::optional<double> parse_slicer_time(std::string_view text) {
  double total = 0.0;
  bool any = false;
  std::size_t i = 0;
  auto skip_spaces = [&] {
    while (i < text.size() && text[i] == ' ') ++i;
  };
  skip_spaces();
  while (i < text.size()) {
    std::size_t j = i;
    while (j < text.size() && text[j] >= '0' && text[j] <= '9') ++j;
    if (j == i || j >= text.size()) return std::nullopt;
    const double n = std::strtod(std::string(text.substr(i, j - i)).c_str(), nullptr);
    switch (text[j]) {
      case 'd': total += n * 86400.0; break;
      case 'h': total += n * 3600.0; break;
      case 'm': total += n * 60.0; break;
      case 's': total += n; break;
      default: return std::nullopt;
    }
    any = true;
    i = j + 1;
    skip_spaces();
  }
  return any ? std::optional(total) : std::nullopt;
}

namespace {

// A temporary folder, removed with everything in it when this goes.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "mechfab-slice-XXXXXX").string();
    if (::mkdtemp(t.data())) path = t;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

// The value after "; key = " in the G-code's comments ("" when absent).
std::string comment_value(const std::string& gcode, std::string_view key) {
  const std::string needle = fmt::format("; {} = ", key);
  const std::size_t at = gcode.rfind(needle);
  if (at == std::string::npos) return "";
  const std::size_t from = at + needle.size(), end = gcode.find('\n', from);
  return gcode.substr(from, end == std::string::npos ? std::string::npos : end - from);
}

// The number after `letter` in a G-code word list ("X1.5 E2.3"), if any.
std::optional<double> word(std::string_view words, char letter) {
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (words[i] != letter || (i > 0 && words[i - 1] != ' ')) continue;
    const std::string rest(words.substr(i + 1, words.find(' ', i) - i - 1));
    char* end = nullptr;
    const double v = std::strtod(rest.c_str(), &end);
    if (end != rest.c_str()) return v;
  }
  return std::nullopt;
}

}  // namespace

std::map<std::string, double> filament_by_role_mm(std::string_view gcode) {
  std::map<std::string, double> by_role;
  std::string role;
  bool relative = false;
  double e = 0.0;
  for (std::size_t at = 0; at < gcode.size();) {
    const std::size_t nl = std::min(gcode.find('\n', at), gcode.size());
    std::string_view line = gcode.substr(at, nl - at);
    at = nl + 1;
    if (line.starts_with(";TYPE:")) {
      role = std::string(line.substr(6));
      while (!role.empty() && (role.back() == '\r' || role.back() == ' ')) role.pop_back();
      continue;
    }
    line = line.substr(0, line.find(';'));
    const std::size_t sp = line.find(' ');
    const std::string_view command = line.substr(0, sp), words = sp == std::string_view::npos ? "" : line.substr(sp);
    if (command == "M82") {
      relative = false;
    } else if (command == "M83") {
      relative = true;
    } else if (command == "G92") {
      if (const auto v = word(words, 'E')) e = *v;
    } else if (command == "G1" || command == "G0") {
      const auto v = word(words, 'E');
      if (!v) continue;
      const double delta = relative ? *v : *v - e;
      if (!relative) e = *v;
      if (word(words, 'X') || word(words, 'Y')) by_role[role] += delta;
    }
  }
  return by_role;
}

Result<PrintEstimate> estimate_print(std::string_view threemf, double time_limit_s, bool supports) {
  TempDir dir;
  if (dir.path.empty()) return make_error(ErrorCode::Internal, "no temporary folder for the slicer");
  const fs::path in = dir.path / "mechanism.3mf", out = dir.path / "mechanism.gcode", log = dir.path / "slicer.log";
  std::ofstream(in, std::ios::binary).write(threemf.data(), static_cast<std::streamsize>(threemf.size()));
  std::vector<std::string> args{"prusa-slicer", "--datadir", (dir.path / "config").string(), "--export-gcode",
                                in.string(),    "--output",  out.string()};
  if (supports) args.emplace_back("--support-material");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    return make_error(ErrorCode::Internal, rc == ENOENT ? "PrusaSlicer is not installed (prusa-slicer is not on the PATH)"
                                                        : fmt::format("PrusaSlicer could not be started ({})", rc));
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) return make_error(ErrorCode::Internal, "lost the slicer's process");
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > time_limit_s) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return make_error(ErrorCode::TimeLimit, fmt::format("PrusaSlicer took longer than {:.0f} s", time_limit_s));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return make_error(ErrorCode::Internal, fmt::format("PrusaSlicer failed on the 3MF (exit {})",
                                                       WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status)));
  std::ifstream f(out, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string gcode = ss.str();
  PrintEstimate e;
  if (gcode.rfind("; generated by ", 0) == 0) {
    const std::size_t end = gcode.find(" on ", 15), nl = gcode.find('\n');
    e.slicer = gcode.substr(15, std::min(end, nl) - 15);
  }
  const auto time = parse_slicer_time(comment_value(gcode, "estimated printing time (normal mode)"));
  const std::string mm = comment_value(gcode, "filament used [mm]"), cm3 = comment_value(gcode, "filament used [cm3]");
  if (!time || mm.empty() || cm3.empty())
    return make_error(ErrorCode::Internal, "PrusaSlicer's G-code gives no print time or filament");
  e.print_time_s = *time;
  e.filament_mm = std::strtod(mm.c_str(), nullptr);
  e.filament_cm3 = std::strtod(cm3.c_str(), nullptr);
  e.supports = supports;
  const auto by_role = filament_by_role_mm(gcode);
  for (const char* role : {"Support material", "Support material interface"})
    if (const auto it = by_role.find(role); it != by_role.end()) e.support_filament_mm += it->second;
  // The filament's volume per mm of its length, from the slicer's own figures.
  if (e.filament_mm > 0.0) e.support_cm3 = e.support_filament_mm * e.filament_cm3 / e.filament_mm;
  return e;
}

}  // namespace mechfab
