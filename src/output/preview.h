// A preview image of per-vertex values on a mesh (`aobox render`): primary
// rays from a default camera that frames the mesh, values interpolated with
// the barycentrics of each hit, so a user can look at a bake instead of
// reading numbers.
//
// Camera: aimed at the centre of the bounding box, by default from a
// "three-quarter" view (35 degrees round from the front, 25 above), far enough that
// the sphere round that centre through the furthest vertex just fits the
// shorter side of the image.
// Shading: pixel = value * ((1 - kHeadlight) + kHeadlight * |n . view|), with
// the interpolated vertex normal n, so the form reads even where the value is
// flat; values are shown like the grey vertex colours of a bake (0..1 ->
// 0..255, no gamma). 2 x 2 samples per pixel on a fixed grid (deterministic).
#pragma once

#include <string>
#include <vector>

#include "core/progress.h"
#include "mesh/mesh.h"
#include "output/image_png.h"

namespace aobox {

enum class UpAxis { y, z };

struct PreviewOptions {
  int width = 800;        // pixels, 1..16384
  int height = 600;       // pixels, 1..16384
  UpAxis up = UpAxis::y;  // the mesh's up axis: +y for scans (bunny, armadillo), +z for CAD and Blender exports
  // Camera direction seen from the mesh: round the up axis from the front
  // (+z for up = y, -y for up = z; positive towards +x) and above it.
  double azimuth_degrees = 35.0;    // three-quarter: enough side to show depth
  double elevation_degrees = 25.0;  // -89..89; a little from above, as one looks at an object on a table
  bool heatmap = false;             // values are errors: colour |value| on the error ramp (output/colour_ramp.h)
  double heatmap_scale = 0.05;      // |error| shown as full red; the default threshold of `aobox compare`
  // See through faces whose (bake) normal points away from the camera, e.g.
  // into a room from outside; off, both sides of a face show its value.
  bool cull_backfaces = false;
  ProgressCallback progress;  // may be empty; phase "render", counted in rows
};

// The background colour: a dark slate blue, unlike any grey (r = g = b) and
// any shaded colour of the error ramp, so the silhouette always shows.
constexpr uint8_t kPreviewBackground[3] = {52, 58, 72};

// Renders `values` (one per vertex of `mesh`). Throws aobox::Error (usage on a
// bad size, internal when the values do not match the mesh or tracing fails).
RgbImage render_preview(const Mesh& mesh, const std::vector<float>& values, const PreviewOptions& options);

}  // namespace aobox
