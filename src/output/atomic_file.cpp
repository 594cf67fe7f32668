#include "output/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "core/path.h"

namespace aobox {

void ensure_writable_target(const std::string& path) {
  if (path.empty()) throw Error(ErrorCode::usage, "output path is empty");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw file_error(ErrorCode::io, path, "is a directory; give an output file name");
  std::string folder = split_path(path).folder_or_dot();
  if (::stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw file_error(ErrorCode::io, path, "cannot be written: folder '" + folder + "' does not exist");
  if (::access(folder.c_str(), W_OK) != 0)
    throw file_error(ErrorCode::io, path, "cannot be written: folder '" + folder + "' is not writable");
}

void ensure_not_same_file(const std::string& input, const std::string& output) {
  struct stat a {}, b {};
  if (::stat(input.c_str(), &a) == 0 && ::stat(output.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
      a.st_ino == b.st_ino)
    throw file_error(ErrorCode::usage, output, "is the input file; aobox never overwrites its input");
}

namespace {
// The folder resolved (symbolic links, "..") and the name: two spellings of
// one path compare equal before the file exists.
std::string resolved_path(const std::string& path) {
  char buf[PATH_MAX];
  PathParts parts = split_path(path);
  std::string folder = parts.folder_or_dot();
  if (::realpath(folder.c_str(), buf)) folder = buf;
  return folder + "/" + parts.name();
}
}  // namespace

void ensure_distinct_outputs(const std::string& a, const std::string& b, const std::string& options) {
  struct stat sa {}, sb {};
  bool same_inode = ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
                    sa.st_ino == sb.st_ino;
  if (same_inode || resolved_path(a) == resolved_path(b))
    throw file_error(ErrorCode::usage, b, options + " name the same file; each output needs its own");
}

AtomicOutputFile::AtomicOutputFile(const std::string& target) : target_(target) {
  ensure_writable_target(target);
  PathParts parts = split_path(target);
  std::string pattern = parts.folder_or_dot() + "/." + parts.name() + ".tmp-XXXXXX";
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  int fd = ::mkstemp(buf.data());
  if (fd < 0) throw file_error(ErrorCode::io, target, std::string("cannot be written: ") + std::strerror(errno));
  ::fchmod(fd, 0644);
  ::close(fd);
  temp_ = buf.data();
}

AtomicOutputFile::~AtomicOutputFile() {
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
}

void AtomicOutputFile::commit() {
  if (::rename(temp_.c_str(), target_.c_str()) != 0)
    throw file_error(ErrorCode::io, target_, std::string("cannot be written: ") + std::strerror(errno));
  committed_ = true;
}

}  // namespace aobox

#include <cstdio>

namespace aobox {
void write_text_file(const std::string& path, const std::string& text) {
  AtomicOutputFile out(path);
  std::FILE* f = std::fopen(out.temp_path().c_str(), "w");
  if (!f) throw file_error(ErrorCode::io, path, "cannot be opened for writing");
  bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) throw file_error(ErrorCode::io, path, "write failed (disk full?)");
  out.commit();
}
}  // namespace aobox
