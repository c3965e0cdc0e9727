// Output files that are either complete or absent.
#include <algorithm>
#include <fstream>

#include <fmt/format.h>
#include <unistd.h>

#include "mechfab/pipeline.hpp"

namespace mechfab {
namespace {

std::filesystem::path partial_name(const std::filesystem::path& path) {
  return path.parent_path() / fmt::format(".{}.partial-{}", path.filename().string(), ::getpid());
}

Result<void> write_bytes(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out) out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::error_code ec;
    std::filesystem::remove(path, ec);
    return make_error(ErrorCode::Internal, fmt::format("cannot write '{}'", path.string()));
  }
  return {};
}

}  // namespace

Result<void> write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  const auto tmp = partial_name(path);
  if (auto r = write_bytes(tmp, bytes); !r) return r;
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return make_error(ErrorCode::Internal, fmt::format("cannot create '{}'", path.string()));
  }
  return {};
}

OutputSet::~OutputSet() {
  if (committed_) return;
  std::error_code ec;
  for (const std::string& n : names_) std::filesystem::remove(partial_name(dir_ / n), ec);
  // Deepest first; remove() leaves a folder that is not empty (something else wrote there).
  for (auto d = created_dirs_.rbegin(); d != created_dirs_.rend(); ++d) std::filesystem::remove(*d, ec);
}

Result<void> OutputSet::add(const std::string& name, std::string_view bytes) {
  const std::filesystem::path relative(name);
  bool plain = !name.empty() && relative.is_relative() && relative.has_filename();
  for (const auto& part : relative) plain = plain && part != "." && part != "..";
  if (!plain) return make_error(ErrorCode::Internal, fmt::format("bad output file name '{}'", name));

  // The folders that do not exist yet are noted before creating them, so that a rollback
  // removes exactly those and never a folder that was there before.
  const std::filesystem::path parent = (dir_ / relative).parent_path();
  std::vector<std::filesystem::path> missing;
  std::error_code ec;
  for (std::filesystem::path p = parent; !p.empty() && !std::filesystem::exists(p, ec); p = p.parent_path()) {
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  std::filesystem::create_directories(parent, ec);
  created_dirs_.insert(created_dirs_.end(), missing.rbegin(), missing.rend());
  if (ec) return make_error(ErrorCode::BadUsage, fmt::format("cannot create the output folder '{}': {}", parent.string(), ec.message()));
  if (std::find(names_.begin(), names_.end(), name) == names_.end()) names_.push_back(name);  // a later stage may redraw it
  return write_bytes(partial_name(dir_ / name), bytes);
}

Result<void> OutputSet::commit() {
  for (const std::string& n : names_) {
    std::error_code ec;
    std::filesystem::rename(partial_name(dir_ / n), dir_ / n, ec);
    if (ec) return make_error(ErrorCode::Internal, fmt::format("cannot create '{}'", (dir_ / n).string()));
  }
  committed_ = true;
  return {};
}

}  // namespace mechfab
