// Records: the points computed in full first and read by the points around
// them (sharing.h). The first level is an independent set, the points of
// locally largest priority within the context's record_rings rings; each
// later level is chosen among the points that could not interpolate, one
// ring apart.
//
// Reads: the context (points' neighbours, which points have a box).
// Writes: Records.
#pragma once

#include "cache/cache_context.h"
#include "cache/cache_stages.h"

namespace aobox {

// A point's fixed pseudo-random priority: records are its local maxima.
uint64_t record_priority(size_t p);

// The first level: points with a box whose priority is the largest within
// record_rings rings (no point without a box is one).
PointSelection choose_first_records(const CacheContext& ctx);

// The next level among the points still `trying` and not shared: those whose
// priority is the largest among such neighbours. Returns how many it chose.
uint64_t choose_next_records(const CacheContext& ctx, const PointSelection& trying, const PointSelection& shared,
                             PointSelection& chosen);

// Gives the selected points that are to be evaluated (not left to the
// fallback) a record slot and its visibility storage.
void add_record_slots(const CacheContext& ctx, const PointSelection& selected,
                      const PointSelection& needs_fallback, Records& records);

// How fast a point's normal turns: radians per unit length, the fastest
// towards a neighbour.
float normal_turn_rate(const CacheContext& ctx, size_t p);

// What points reading a record need of it besides its visibility: its
// near-open fraction, near radius, turn rate
// and reach. Reads the near fields; writes Records' per-point fields for the
// selected records.
void finish_records(const CacheContext& ctx, const PointSelection& selected, const NearFields& near,
                    Records& records);

}  // namespace aobox
