// libFuzzer targets, one per format: arbitrary bytes through that format's
// library-free pre-scan (src/mesh/prescan.h), from memory, without OpenMesh
// and without files. Built four times, AOBOX_PRESCAN_FORMAT naming the
// format (fuzz_prescan_off, _ply, _stl, _obj).
//
// InputProblem is the expected way to refuse bad input; anything else that
// escapes, a crash, a sanitizer report or a hang is a finding. What a scan
// hands on is checked too: a normalised OFF must scan again to
// itself (the normal form is a fixed point), a PLY the pre-scan sends to
// aobox's own reader must be read by it without any other error, and an
// STL's mesh must hold every facet.
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "mesh/prescan.h"

namespace {

void fuzz_off(const std::string& bytes) {
  std::istringstream in(bytes);
  aobox::OffScan scan = aobox::prescan_off(in);
  std::istringstream again(scan.normalised);
  aobox::OffScan second = aobox::prescan_off(again);  // must not throw
  if (second.normalised != scan.normalised || second.face_colours != 0) std::abort();
}

void fuzz_ply(const std::string& bytes) {
  std::istringstream in(bytes);
  aobox::PlyLayout layout = aobox::prescan_ply(in, bytes.size());
  if (layout.openmesh_reads) return;
  std::istringstream body(bytes);
  const std::string property = "ao";
  std::vector<float> values;
  aobox::Mesh mesh = aobox::read_ply_with_own_reader(body, layout, &property, &values);
  if (!values.empty() && values.size() != mesh.vertex_count()) std::abort();
  for (uint32_t v : mesh.face_vertices)
    if (v >= mesh.vertex_count()) std::abort();
}

void fuzz_stl(const std::string& bytes) {
  std::istringstream in(bytes);
  aobox::StlScan scan = aobox::prescan_stl(in, bytes.size());
  if (scan.corners.size() != 9 * scan.triangles) std::abort();
  aobox::Mesh mesh = aobox::stl_mesh(scan);
  if (mesh.face_count() != scan.triangles || mesh.vertex_count() > 3 * scan.triangles) std::abort();
}

void fuzz_obj(const std::string& bytes) {
  std::istringstream in(bytes);
  std::string text = aobox::obj_text_normalised(in);
  std::istringstream lines(text.empty() ? bytes : text);
  aobox::find_bad_obj_face_line(lines);
  std::istringstream vertices(text.empty() ? bytes : text);
  aobox::find_bad_obj_vertex_line(vertices);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    AOBOX_PRESCAN_FUZZ(bytes);
  } catch (const aobox::InputProblem&) {
    // refused with a message: the expected outcome for most inputs
  }
  return 0;
}
