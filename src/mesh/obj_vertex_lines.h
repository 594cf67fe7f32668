// The `v` lines of an OBJ file, read as text (for what OpenMesh's OBJ reader
// drops or does not hand over).
#pragma once

#include <cstddef>
#include <istream>
#include <sstream>
#include <string>

namespace aobox {

// Calls visit(number, fields) for every `v` line of the OBJ text `in`, in
// file order, which is the order read_mesh numbers vertices in: `number` is
// the 1-based line number, `fields` the line after "v " (or "v\t"). Stops
// when visit returns false.
template <typename Visit>
void for_each_obj_vertex_line(std::istream& in, Visit&& visit) {
  std::string line;
  size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.size() < 2 || line[0] != 'v' || (line[1] != ' ' && line[1] != '\t')) continue;
    std::istringstream fields(line.substr(2));
    if (!visit(number, fields)) return;
  }
}

}  // namespace aobox
