// Splitting a file path into folder, stem and suffix, the one place that
// knows where a path's name and suffix begin (output names derived from an
// input or output path: OUT_unwrapped.obj, sweep prefixes and cache files,
// temporary files beside a target).
#pragma once

#include <string>

namespace aobox {

// A path as folder + stem + suffix, whose concatenation is the path itself:
//   "meshes/bunny.obj"  -> folder "meshes/", stem "bunny",  suffix ".obj"
//   "a.b/c"             -> folder "a.b/",    stem "c",      suffix ""  (a dot in a folder is no suffix)
//   "x.tar.gz"          -> folder "",        stem "x.tar",  suffix ".gz" (only the last dot)
//   "dir/.hidden"       -> folder "dir/",    stem ".hidden", suffix "" (a leading dot starts a name, as in
//                                                                      std::filesystem::path::stem;
//                                                                      "." and ".." likewise)
// Only '/' separates folders.
struct PathParts {
  std::string folder;  // up to and including the last '/', "" when there is none
  std::string stem;    // the file name without its suffix
  std::string suffix;  // from the last '.' of the file name (kept as written, not lower-cased), or ""

  std::string name() const { return stem + suffix; }
  // The folder to open or stat: "." for "", "/" for "/", else without the trailing '/'.
  std::string folder_or_dot() const;
};

PathParts split_path(const std::string& path);

}  // namespace aobox
