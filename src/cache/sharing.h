// Sharing over the mesh neighbourhood: a point that is not a record reads
// the records within share_rings rings, each evaluated with the point's own
// normal, and interpolates them when they agree (spread below share_spread),
// face about the same way, lie around the point and within their reach; a
// few probe rays of its own then check the records' near-open fraction.
// (Interpolating the records' own values limited sharing to records facing
// within 10 degrees; carrying over only the near field made seams where
// boxes of different sizes meet: docs/cache.md.)
//
// Reads: the context, Records, PointResults' needs_fallback.
// Writes: Sharing for the points `trying`; counter rays_near (probes).
#pragma once

#include "cache/cache_context.h"
#include "cache/cache_stages.h"
#include "cache/mesh_rings.h"

namespace aobox {

// Per point, the records within share_rings rings, in index order.
struct NearbyRecords {
  std::vector<uint32_t> offsets, records;
};

Sharing make_sharing(const CacheContext& ctx);

// The records (not left to the fallback) within share_rings rings of each
// point `trying`. Found from whichever side is smaller; both give the same
// lists (test_cache_stages.cpp).
NearbyRecords find_nearby_records(const CacheContext& ctx, const PointSelection& trying, const Records& records,
                                  const PointSelection& needs_fallback, MeshRings& rings);
// The same, searching from every record (exposed for the test).
NearbyRecords find_nearby_records_from_records(const CacheContext& ctx, const PointSelection& trying,
                                               const std::vector<uint32_t>& record_points, MeshRings& rings);
NearbyRecords find_nearby_records_from_points(const CacheContext& ctx, const PointSelection& trying,
                                              const Records& records, const PointSelection& needs_fallback,
                                              MeshRings& rings);

// One sharing pass over the points `trying`, against their nearby records,
// then the probes.
void share_with_records(const CacheContext& ctx, const PointSelection& trying, const NearbyRecords& nearby,
                        const Records& records, Sharing& sharing, CacheCounters& counters);

// find_nearby_records, then share_with_records, for the points `trying`.
// Shared (ctx.share): MPI ranks split those points (stage_share.h) and
// exchange what sharing wrote of them; every point's result depends only on
// the records around it.
void share_trying_points(const CacheContext& ctx, const PointSelection& trying, const Records& records,
                         const PointSelection& needs_fallback, MeshRings& rings, Sharing& sharing,
                         CacheCounters& counters);

}  // namespace aobox
