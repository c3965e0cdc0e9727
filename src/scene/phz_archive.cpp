// libzip adapter: the only file that includes <zip.h>.
//
// A .phz is read from memory and only its `scene.phn` member is decompressed, so a member
// name such as "../../etc/x" can never cause a write; the decompressed size is capped
// while reading (the header's size could lie).
#include <memory>

#include <fmt/format.h>
#include <zip.h>

#include "mechfab/read_scene.hpp"

namespace mechfab {
namespace {

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }
};
struct FileCloser {
  void operator()(zip_file_t* f) const { zip_fclose(f); }
};

std::unexpected<Error> bad(std::string_view file, std::string message) {
  return std::unexpected(Error{ErrorCode::BadInput, std::move(message), SourceLocation{std::string(file), 0, 0}});
}

}  // namespace

Result<std::string> unpack_phz(std::string_view bytes, std::string_view file, std::size_t max_unpacked_bytes) {
  zip_error_t err;
  zip_error_init(&err);
  zip_source_t* src = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &err);
  if (!src) return bad(file, "cannot read the archive");
  std::unique_ptr<zip_t, ZipCloser> za(zip_open_from_source(src, ZIP_RDONLY | ZIP_CHECKCONS, &err));
  if (!za) {
    zip_source_free(src);
    const std::string why = zip_error_strerror(&err);
    zip_error_fini(&err);
    return bad(file, fmt::format("not a valid .phz (zip) archive: {}", why));
  }
  zip_error_fini(&err);
  const zip_int64_t index = zip_name_locate(za.get(), "scene.phn", ZIP_FL_NOCASE | ZIP_FL_NODIR);
  if (index < 0) return bad(file, "the .phz archive has no scene.phn member");
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat_index(za.get(), static_cast<zip_uint64_t>(index), 0, &st) != 0)
    return bad(file, "cannot read the scene.phn entry of the archive");
  if ((st.valid & ZIP_STAT_SIZE) && st.size > max_unpacked_bytes)
    return bad(file, fmt::format("scene.phn unpacks to {} bytes, more than the {} bytes accepted", st.size,
                                 max_unpacked_bytes));
  std::unique_ptr<zip_file_t, FileCloser> f(zip_fopen_index(za.get(), static_cast<zip_uint64_t>(index), 0));
  if (!f) return bad(file, fmt::format("cannot open scene.phn in the archive: {}", zip_strerror(za.get())));
  std::string out;
  char buf[1 << 16];
  for (;;) {
    const zip_int64_t n = zip_fread(f.get(), buf, sizeof buf);
    if (n < 0) return bad(file, fmt::format("corrupt scene.phn in the archive: {}", zip_file_strerror(f.get())));
    if (n == 0) break;
    if (out.size() + static_cast<std::size_t>(n) > max_unpacked_bytes)
      return bad(file, fmt::format("scene.phn unpacks to more than the {} bytes accepted", max_unpacked_bytes));
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

Result<std::string> pack_phz(std::string_view scene_text) {
  zip_error_t err;
  zip_error_init(&err);
  zip_source_t* src = zip_source_buffer_create(nullptr, 0, 0, &err);
  if (!src) return make_error(ErrorCode::Internal, "cannot create an archive buffer");
  zip_source_keep(src);
  zip_t* za = zip_open_from_source(src, ZIP_TRUNCATE, &err);
  if (!za) {
    zip_source_free(src);
    return make_error(ErrorCode::Internal, "cannot create an archive");
  }
  zip_source_t* member = zip_source_buffer(za, scene_text.data(), scene_text.size(), 0);
  if (!member || zip_file_add(za, "scene.phn", member, ZIP_FL_ENC_UTF_8) < 0) {
    if (member) zip_source_free(member);
    zip_discard(za);
    zip_source_free(src);
    return make_error(ErrorCode::Internal, "cannot add scene.phn to the archive");
  }
  if (zip_close(za) != 0) {
    zip_discard(za);
    zip_source_free(src);
    return make_error(ErrorCode::Internal, "cannot write the archive");
  }
  std::string out;
  if (zip_source_open(src) == 0) {
    zip_source_seek(src, 0, SEEK_END);
    const zip_int64_t size = zip_source_tell(src);
    zip_source_seek(src, 0, SEEK_SET);
    if (size > 0) {
      out.resize(static_cast<std::size_t>(size));
      zip_source_read(src, out.data(), static_cast<zip_uint64_t>(size));
    }
    zip_source_close(src);
  }
  zip_source_free(src);
  if (out.empty()) return make_error(ErrorCode::Internal, "the archive came out empty");
  return out;
}

}  // namespace mechfab
