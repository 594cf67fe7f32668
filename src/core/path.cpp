#include "core/path.h"

namespace aobox {

std::string PathParts::folder_or_dot() const {
  if (folder.empty()) return ".";
  if (folder.size() == 1) return folder;
  return folder.substr(0, folder.size() - 1);
}

PathParts split_path(const std::string& path) {
  PathParts parts;
  size_t slash = path.find_last_of('/');
  size_t name_begin = slash == std::string::npos ? 0 : slash + 1;
  parts.folder = path.substr(0, name_begin);
  std::string name = path.substr(name_begin);
  size_t dot = name.find_last_of('.');
  if (dot == std::string::npos || dot == 0 || name == "..") {
    parts.stem = name;
  } else {
    parts.stem = name.substr(0, dot);
    parts.suffix = name.substr(dot);
  }
  return parts;
}

}  // namespace aobox
