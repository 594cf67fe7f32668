#include "output/preview.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/parallel.h"
#include "mesh/mesh_check.h"
#include "output/colour_ramp.h"
#include "tracing/scene.h"

namespace aobox {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Weight of the headlight term: enough to read the form on a flat bake, small
// enough that the grey still says the value (a fully open surface stays >= 75%).
constexpr float kHeadlight = 0.25f;
// Vertical field of view; 35 degrees is a "normal" lens (about 38 mm on 35 mm
// film), free of wide-angle distortion.
constexpr double kFieldOfViewY = 35.0 * kPi / 180.0;
// Room around the bounding sphere so the silhouette never touches the border.
constexpr double kMargin = 1.05;
// 2 x 2 samples per pixel: smooth silhouettes at 4 rays per pixel, still a
// fraction of a second for 800 x 600.
constexpr int kSamplesPerAxis = 2;
// With cull_backfaces, a ray passes through at most this many back faces
// (walls of a room seen from outside); beyond that the pixel is background.
constexpr int kMaxBackfaces = 16;

struct Camera {
  Vec3f eye, forward, right, up;  // scene's local frame; right/up scaled by tan(half field of view)
};

// `radius`: of a sphere round the local origin (the bounds centre) holding the mesh.
Camera default_camera(float radius, const PreviewOptions& options) {
  double azimuth = options.azimuth_degrees * kPi / 180.0, elevation = options.elevation_degrees * kPi / 180.0;
  // View direction in a y-up, front = +z convention, then mapped for z-up
  // (front = -y, as Blender's front view).
  Vec3d to_eye(std::sin(azimuth) * std::cos(elevation), std::sin(elevation), std::cos(azimuth) * std::cos(elevation));
  Vec3d world_up(0, 1, 0);
  if (options.up == UpAxis::z) {
    to_eye = Vec3d(to_eye.x, -to_eye.z, to_eye.y);
    world_up = Vec3d(0, 0, 1);
  }
  double aspect = double(options.width) / double(options.height);
  double tan_y = std::tan(0.5 * kFieldOfViewY), tan_x = tan_y * aspect;
  // The sphere of radius r fits a view cone of half-angle a at distance r / sin(a).
  double half_angle = std::atan(std::min(tan_x, tan_y));
  double distance = kMargin * double(radius) / std::sin(half_angle);

  Vec3d forward = -normalize_or_zero(to_eye);
  Vec3d right = normalize_or_zero(cross(forward, world_up));
  Vec3d up = cross(right, forward);
  Camera c;
  c.eye = Vec3f(to_eye * distance);  // the local frame is centred on the bounds
  c.forward = Vec3f(forward);
  c.right = Vec3f(right * tan_x);
  c.up = Vec3f(up * tan_y);
  return c;
}

}  // namespace

RgbImage render_preview(const Mesh& mesh, const std::vector<float>& values, const PreviewOptions& options) {
  constexpr int kMaxSide = 16384;  // 16k x 16k x 3 bytes = 768 MB: beyond that it is a typo
  if (options.width < 1 || options.height < 1 || options.width > kMaxSide || options.height > kMaxSide)
    throw Error(ErrorCode::usage, "image size must be 1.." + std::to_string(kMaxSide) + " pixels per side");
  // Beyond +-89 degrees the view direction meets the up axis and "right" is undefined.
  if (!(std::fabs(options.elevation_degrees) <= 89.0) || !std::isfinite(options.azimuth_degrees))
    throw Error(ErrorCode::usage, "camera elevation must be within -89..89 degrees");
  if (values.size() != mesh.vertex_count())
    throw Error(ErrorCode::internal, "render_preview: one value per vertex expected");

  std::unique_ptr<TracedScene> scene = TracedScene::build(mesh, triangulate(mesh));
  const std::vector<std::array<uint32_t, 3>>& triangles = scene->triangles();
  std::vector<Vec3f> normals = vertex_normals(mesh);
  // Tighter than the frame's half diagonal (the box's corners are often empty).
  float radius = 0;
  for (const Vec3f& p : scene->local_positions()) radius = std::max(radius, length(p));
  if (!(radius > 0)) radius = scene->frame().radius;
  Camera camera = default_camera(radius, options);

  auto interpolated_normal = [&](const RayHit& hit) {
    const auto& t = triangles[hit.triangle];
    return normals[t[0]] * (1.0f - hit.u - hit.v) + normals[t[1]] * hit.u + normals[t[2]] * hit.v;
  };
  // Which side of a triangle is its front: the side the bake's normals are on
  // (they may disagree with the winding). Flat, so that smooth normals bent
  // away near a silhouette do not punch holes into a closed surface.
  const std::vector<Vec3f>& local = scene->local_positions();
  auto face_normal = [&](uint32_t triangle) {
    const auto& t = triangles[triangle];
    Vec3f n = cross(local[t[1]] - local[t[0]], local[t[2]] - local[t[0]]);
    return dot(n, normals[t[0]] + normals[t[1]] + normals[t[2]]) < 0.0f ? -n : n;
  };
  // A ray continues past a back face from just beyond it: a relative step of
  // 1e-5 is ~100 float ulps, so the face is never hit again, yet far thinner
  // than any wall.
  const float step_past = 1e-5f;

  RgbImage image(options.width, options.height);
  const int w = options.width, h = options.height;
  const int samples = kSamplesPerAxis * kSamplesPerAxis;
  ProgressCounter counter(options.progress, "render", size_t(h));
  parallel_for(size_t(h), 1, [&](size_t row_begin, size_t row_end) {
    enable_fast_float_mode();
    std::vector<Ray> rays(size_t(w) * size_t(samples));
    std::vector<RayHit> hits(rays.size()), again_hits;
    std::vector<Ray> again;
    std::vector<size_t> back;
    for (size_t row = row_begin; row < row_end; ++row) {
      for (int x = 0; x < w; ++x)
        for (int s = 0; s < samples; ++s) {
          // Sample s at the centre of its cell of a k x k grid over the pixel.
          float px = (float(x) + (float(s % kSamplesPerAxis) + 0.5f) / kSamplesPerAxis) / float(w);
          float py = (float(row) + (float(s / kSamplesPerAxis) + 0.5f) / kSamplesPerAxis) / float(h);
          Ray& r = rays[size_t(x) * samples + size_t(s)];
          r.origin = camera.eye;
          r.direction = camera.forward + camera.right * (2.0f * px - 1.0f) + camera.up * (1.0f - 2.0f * py);
          r.t_near = 0.0f;
          r.t_far = INFINITY;
        }
      scene->intersect_hits(rays.data(), rays.size(), hits.data());
      if (options.cull_backfaces) {
        // Trace on past back faces, only the rays that hit one, in batches.
        for (int pass = 0; pass <= kMaxBackfaces; ++pass) {
          back.clear();
          for (size_t i = 0; i < hits.size(); ++i)
            if (hits[i].hit() && dot(face_normal(hits[i].triangle), rays[i].direction) > 0.0f) back.push_back(i);
          if (back.empty()) break;
          if (pass == kMaxBackfaces) {
            for (size_t i : back) hits[i] = RayHit();
            break;
          }
          again.resize(back.size());
          again_hits.resize(back.size());
          for (size_t j = 0; j < back.size(); ++j) {
            again[j] = rays[back[j]];
            again[j].t_near = hits[back[j]].t + step_past * hits[back[j]].t;
          }
          scene->intersect_hits(again.data(), again.size(), again_hits.data());
          for (size_t j = 0; j < back.size(); ++j) hits[back[j]] = again_hits[j];
        }
      }
      for (int x = 0; x < w; ++x) {
        float sum[3] = {0, 0, 0};
        for (int s = 0; s < samples; ++s) {
          const RayHit& hit = hits[size_t(x) * samples + size_t(s)];
          if (!hit.hit()) {
            for (int k = 0; k < 3; ++k) sum[k] += kPreviewBackground[k];
            continue;
          }
          const auto& t = triangles[hit.triangle];
          float b0 = 1.0f - hit.u - hit.v;
          Vec3f n = normalize_or_zero(interpolated_normal(hit));
          Vec3f d = normalize_or_zero(rays[size_t(x) * samples + size_t(s)].direction);
          float shade = (1.0f - kHeadlight) + kHeadlight * std::fabs(dot(n, d));
          if (options.heatmap) {
            // |error| interpolated, as a viewer interpolates the heatmap's vertex colours.
            float e = std::fabs(values[t[0]]) * b0 + std::fabs(values[t[1]]) * hit.u + std::fabs(values[t[2]]) * hit.v;
            Rgb8 c = error_ramp_colour(e, options.heatmap_scale);
            for (int k = 0; k < 3; ++k) sum[k] += float(c[k]) * shade;
          } else {
            float a = values[t[0]] * b0 + values[t[1]] * hit.u + values[t[2]] * hit.v;
            float grey = 255.0f * std::min(1.0f, std::max(0.0f, a)) * shade;
            for (int k = 0; k < 3; ++k) sum[k] += grey;
          }
        }
        uint8_t* p = image.pixel(x, int(row));
        for (int k = 0; k < 3; ++k) p[k] = uint8_t(std::lround(std::min(255.0f, sum[k] / float(samples))));
      }
      counter.add(1);
    }
  });
  return image;
}

}  // namespace aobox
