// Adapter: Embree 3 behind aobox's RayQuery interface.
#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <string>
#include <utility>

#include "core/error.h"
#include "tracing/ray_offset.h"
#include "tracing/scene.h"

namespace aobox {

namespace {

constexpr size_t kPacket = 16;
constexpr size_t kStream = 256;

void embree_error(void* user, RTCError code, const char* message) {
  auto* last = static_cast<std::string*>(user);
  if (last->empty()) *last = std::string("Embree error ") + std::to_string(int(code)) + ": " + (message ? message : "");
}

void init_context(RTCIntersectContext& context, bool coherent) {
  rtcInitIntersectContext(&context);
  context.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
}

void to_rtc(const Ray& r, const Vec3f& origin, RTCRay& out) {
  out.org_x = origin.x;
  out.org_y = origin.y;
  out.org_z = origin.z;
  out.tnear = r.t_near;
  out.dir_x = r.direction.x;
  out.dir_y = r.direction.y;
  out.dir_z = r.direction.z;
  out.time = 0.0f;
  out.tfar = r.t_far;
  out.mask = 0xffffffffu;
  out.id = 0;
  out.flags = 0;
}

// origin(ray) gives the origin to trace from (TracedScene::Impl::contact_origin).
template <typename Packet, typename Origin>
int fill_packet(const Ray* rays, size_t n, Packet& p, int* valid, Origin&& origin) {
  for (size_t i = 0; i < kPacket; ++i) {
    if (i < n) {
      const Ray& r = rays[i];
      const Vec3f o = origin(r);
      p.org_x[i] = o.x;
      p.org_y[i] = o.y;
      p.org_z[i] = o.z;
      p.tnear[i] = r.t_near;
      p.dir_x[i] = r.direction.x;
      p.dir_y[i] = r.direction.y;
      p.dir_z[i] = r.direction.z;
      p.tfar[i] = r.t_far;
      p.time[i] = 0.0f;
      p.mask[i] = 0xffffffffu;
      p.id[i] = 0;
      p.flags[i] = 0;
      valid[i] = -1;
    } else {
      // An inactive lane still holds a well-formed ray (Embree's debug
      // checks read every lane of a coherent packet; stale stack memory
      // failed them under valgrind): unit direction, t_far below t_near.
      p.org_x[i] = p.org_y[i] = p.org_z[i] = 0.0f;
      p.dir_x[i] = p.dir_y[i] = 0.0f;
      p.dir_z[i] = 1.0f;
      p.tnear[i] = 0.0f;
      p.tfar[i] = -INFINITY;
      p.time[i] = 0.0f;
      p.mask[i] = 0u;
      p.id[i] = 0;
      p.flags[i] = 0;
      valid[i] = 0;
    }
  }
  return int(std::min(n, kPacket));
}

// Traces `count` rays in 16-ray packets with rtcIntersect16 and the coherent
// hint, then calls emit(index, packet, lane) for every ray in order: the ray
// rays[index] is lane `lane` of `packet`, whose hit.geomID is
// RTC_INVALID_GEOMETRY_ID when it hit nothing.
template <typename Origin, typename Emit>
void intersect_packets(RTCScene scene, const Ray* rays, size_t count, Origin&& origin, Emit&& emit) {
  RTCIntersectContext context;
  init_context(context, true);
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[kPacket];
  for (size_t begin = 0; begin < count; begin += kPacket) {
    int n = fill_packet(rays + begin, count - begin, packet.ray, valid, origin);
    for (size_t i = 0; i < kPacket; ++i) {
      packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, scene, &context, &packet);
    for (int i = 0; i < n; ++i) emit(begin + size_t(i), packet, i);
  }
}

struct PointQueryState {
  const Box3f* box;
  const std::vector<Vec3f>* positions;
  const std::vector<std::array<uint32_t, 3>>* triangles;
  const std::function<bool(uint32_t)>* visit;
  bool stopped = false;
};

bool point_query_callback(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<PointQueryState*>(args->userPtr);
  if (s->stopped) return false;
  const auto& t = (*s->triangles)[args->primID];
  Box3f tb;
  for (uint32_t v : t) tb.extend((*s->positions)[v]);
  const Box3f& b = *s->box;
  if (tb.hi.x < b.lo.x || tb.lo.x > b.hi.x || tb.hi.y < b.lo.y || tb.lo.y > b.hi.y || tb.hi.z < b.lo.z ||
      tb.lo.z > b.hi.z)
    return false;
  if (!(*s->visit)(args->primID)) {
    s->stopped = true;
    args->query->radius = 0.0f;  // shrink the query so traversal ends quickly
    return true;
  }
  return false;
}

// Distance from p to the triangle abc (Ericson, Real-Time Collision
// Detection, 5.1.5), in double.
double distance_to_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  Vec3d ab = b - a, ac = c - a, ap = p - a;
  double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return length(ap);
  Vec3d bp = p - b;
  double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return length(bp);
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return length(p - (a + ab * (d1 / (d1 - d3))));
  Vec3d cp = p - c;
  double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return length(cp);
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return length(p - (a + ac * (d2 / (d2 - d6))));
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return length(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
  double denom = 1.0 / (va + vb + vc);
  return length(p - (a + ab * (vb * denom) + ac * (vc * denom)));
}

// The contact triangles of one origin, gathered by an Embree point query.
struct ContactSearch {
  const std::vector<Vec3f>* positions;
  const std::vector<std::array<uint32_t, 3>>* triangles;
  Vec3d origin;
  double tolerance;
  static constexpr size_t kMax = 8;
  ContactPlane planes[kMax];
  size_t count = 0;
};

bool contact_callback(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<ContactSearch*>(args->userPtr);
  const auto& t = (*s->triangles)[args->primID];
  Vec3d a((*s->positions)[t[0]]), b((*s->positions)[t[1]]), c((*s->positions)[t[2]]);
  Vec3d n = cross(b - a, c - a);
  double len = length(n);
  if (!(len > 0) || !std::isfinite(len)) return false;  // degenerate: no side
  // The distance to the plane bounds the distance to the triangle from
  // below: most candidates (triangles whose bounds hold the origin, such as
  // a wall's over a floor) end here, before the exact test. The margin
  // keeps the exact test for every triangle it could accept.
  if (std::fabs(dot(s->origin - a, n)) > s->tolerance * (1.0 + 1e-9) * len) return false;
  if (distance_to_triangle(s->origin, a, b, c) > s->tolerance) return false;
  n = n * (1.0 / len);
  for (size_t i = 0; i < s->count; ++i)
    if (dot(s->planes[i].normal, n) > 1.0 - 1e-12 &&
        std::fabs(dot(s->origin - s->planes[i].point, n) - dot(s->origin - a, n)) <= 1e-3 * s->tolerance)
      return false;  // the same plane again (a neighbouring triangle)
  if (s->count < ContactSearch::kMax) s->planes[s->count++] = {a, n};
  return false;
}

}  // namespace

struct TracedScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string last_error;
  SceneFrame frame;
  std::vector<Vec3f> positions;  // local frame
  std::vector<float> padded_vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
  uint64_t id = 0;  // tells scenes (and rule changes) apart in the per-thread contact cache
  bool contact_rule = true;
  // The fastest of the three on AO rays, at 1 and all threads (bench/aobox_bench, docs/performance.md).
  TraceMode mode = TraceMode::stream;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  // The origin a ray is traced from: its own, lifted off the surfaces it
  // lies on (the contact rule, tracing/ray_offset.h). Only rays with
  // t_near = 0, those that start at an offset origin; a ray with t_near > 0
  // (a point without a normal) already ignores everything within t_near.
  // Consecutive rays share their origin (a point's rays), so the last
  // answer is kept per thread.
  Vec3f contact_origin(const Ray& r) const {
    if (r.t_near != 0.0f || !contact_rule) return r.origin;
    struct Last {
      uint64_t scene = 0;
      Vec3f in, out;
    };
    thread_local Last last;
    if (last.scene == id && last.in == r.origin) return last.out;
    ContactSearch s;
    s.positions = &positions;
    s.triangles = &triangles;
    s.origin = Vec3d(r.origin);
    const float tolerance = contact_tolerance(r.origin, frame.radius);
    s.tolerance = double(tolerance);
    RTCPointQuery query;
    query.x = r.origin.x;
    query.y = r.origin.y;
    query.z = r.origin.z;
    query.time = 0.0f;
    query.radius = tolerance;
    RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    rtcPointQuery(scene, &query, &context, contact_callback, &s);
    Vec3f out = r.origin;
    if (s.count) out = Vec3f(lift_off_contacts(s.origin, s.planes, s.count, s.tolerance));
    last = {id, r.origin, out};
    return out;
  }
};

namespace {
std::atomic<uint64_t> next_scene_id{1};
}  // namespace

TracedScene::TracedScene() : impl_(std::make_unique<Impl>()) {}
TracedScene::~TracedScene() = default;

void enable_fast_float_mode() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

std::unique_ptr<TracedScene> TracedScene::build(const Mesh& mesh, Triangulation triangulation) {
  std::unique_ptr<TracedScene> ts(new TracedScene());
  Impl& im = *ts->impl_;
  im.id = next_scene_id++;
  // The frame fits the vertices the triangles use. A vertex no triangle uses
  // (a stray point of a scan, 1e6 away) would otherwise move the local origin
  // and grow the radius, and with it the ray offset, until the geometry lost
  // its float precision: such a point made the inside of a unit sphere read
  // open (tests/test_stability.cpp, IsolatedVertices). Unreferenced vertices
  // still get local positions, only coarser ones far from the geometry.
  Box3d bounds;
  for (const auto& triangle : triangulation.triangles)
    for (uint32_t v : triangle) bounds.extend(mesh.positions[v]);
  if (bounds.empty()) bounds = mesh.bounds();
  im.frame.origin = bounds.center();
  double radius = 0.5 * bounds.diagonal();
  im.frame.radius = radius > 0 ? float(radius) : 1.0f;

  im.positions.resize(mesh.vertex_count());
  for (size_t v = 0; v < mesh.vertex_count(); ++v) im.positions[v] = im.frame.to_local(mesh.positions[v]);
  im.triangles = std::move(triangulation.triangles);
  // Embree reads the last vertex with a 16-byte load: pad by one float.
  im.padded_vertices.resize(3 * im.positions.size() + 1, 0.0f);
  std::memcpy(im.padded_vertices.data(), im.positions.data(), sizeof(float) * 3 * im.positions.size());

  im.device = rtcNewDevice(nullptr);
  if (!im.device) throw Error(ErrorCode::internal, "cannot create an Embree device");
  rtcSetDeviceErrorFunction(im.device, embree_error, &im.last_error);
  im.scene = rtcNewScene(im.device);
  // Robust mode: rays cannot slip through the shared edges of a closed surface.
  rtcSetSceneFlags(im.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(im.scene, RTC_BUILD_QUALITY_MEDIUM);

  RTCGeometry geom = rtcNewGeometry(im.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, im.padded_vertices.data(), 0,
                             3 * sizeof(float), im.positions.size());
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, im.triangles.data(), 0,
                             3 * sizeof(uint32_t), im.triangles.size());
  rtcCommitGeometry(geom);
  rtcAttachGeometry(im.scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(im.scene);
  if (!im.last_error.empty()) throw Error(ErrorCode::internal, "building the ray-tracing scene: " + im.last_error);
  return ts;
}

const SceneFrame& TracedScene::frame() const { return impl_->frame; }
const std::vector<Vec3f>& TracedScene::local_positions() const { return impl_->positions; }
const std::vector<std::array<uint32_t, 3>>& TracedScene::triangles() const { return impl_->triangles; }
void TracedScene::set_trace_mode(TraceMode mode) { impl_->mode = mode; }
void TracedScene::set_contact_rule(bool on) {
  impl_->contact_rule = on;
  impl_->id = next_scene_id++;
}

void TracedScene::occluded(const Ray* rays, size_t count, uint8_t* occluded) const {
  RTCIntersectContext context;
  switch (impl_->mode) {
    case TraceMode::single: {
      init_context(context, false);
      for (size_t i = 0; i < count; ++i) {
        RTCRay r;
        to_rtc(rays[i], impl_->contact_origin(rays[i]), r);
        rtcOccluded1(impl_->scene, &context, &r);
        occluded[i] = r.tfar < 0.0f;
      }
      break;
    }
    case TraceMode::stream: {
      // Whole batches of up to kStream rays per call: Embree's stream API
      // regroups them itself, and bigger streams measured 17% faster than
      // 16-ray calls (docs/performance.md). The buffer lives on the stack.
      init_context(context, false);
      RTCRay batch[kStream];
      for (size_t begin = 0; begin < count; begin += kStream) {
        size_t n = std::min(kStream, count - begin);
        for (size_t i = 0; i < n; ++i) to_rtc(rays[begin + i], impl_->contact_origin(rays[begin + i]), batch[i]);
        rtcOccluded1M(impl_->scene, &context, batch, unsigned(n), sizeof(RTCRay));
        for (size_t i = 0; i < n; ++i) occluded[begin + i] = batch[i].tfar < 0.0f;
      }
      break;
    }
    case TraceMode::packet16: {
      // AO rays from one point scatter over a hemisphere: incoherent, which
      // measured faster than the coherent hint even for these packets.
      init_context(context, false);
      alignas(64) RTCRay16 packet;
      alignas(64) int valid[kPacket];
      for (size_t begin = 0; begin < count; begin += kPacket) {
        int n = fill_packet(rays + begin, count - begin, packet, valid,
                            [&](const Ray& r) { return impl_->contact_origin(r); });
        rtcOccluded16(valid, impl_->scene, &context, &packet);
        for (int i = 0; i < n; ++i) occluded[begin + size_t(i)] = packet.tfar[i] < 0.0f;
      }
      break;
    }
  }
}

void TracedScene::intersect(const Ray* rays, size_t count, float* t_hit, uint32_t* triangle) const {
  intersect_packets(
      impl_->scene, rays, count, [&](const Ray& r) { return impl_->contact_origin(r); },
      [&](size_t k, const RTCRayHit16& packet, int i) {
        bool hit = packet.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
        t_hit[k] = hit ? packet.ray.tfar[i] : INFINITY;
        if (triangle) triangle[k] = hit ? packet.hit.primID[i] : UINT32_MAX;
      });
}

void TracedScene::intersect_hits(const Ray* rays, size_t count, RayHit* hits) const {
  // Primary rays of previews start off the surfaces: no contact rule.
  intersect_packets(
      impl_->scene, rays, count, [](const Ray& r) { return r.origin; },
      [&](size_t k, const RTCRayHit16& packet, int i) {
        RayHit& h = hits[k];
        h = RayHit();
        if (packet.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) return;
        h.t = packet.ray.tfar[i];
        h.triangle = packet.hit.primID[i];
        h.u = packet.hit.u[i];
        h.v = packet.hit.v[i];
      });
}

void TracedScene::triangles_near(const Box3f& box, const std::function<bool(uint32_t)>& visit) const {
  if (box.empty()) return;
  PointQueryState state{&box, &impl_->positions, &impl_->triangles, &visit};
  Vec3f c = box.center();
  RTCPointQuery query;
  query.x = c.x;
  query.y = c.y;
  query.z = c.z;
  query.time = 0.0f;
  query.radius = 0.5f * box.diagonal() * 1.0001f + 1e-30f;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, point_query_callback, &state);
}

}  // namespace aobox
