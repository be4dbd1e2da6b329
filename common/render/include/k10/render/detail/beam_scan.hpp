#pragma once
// The packed first pass of a beam ray's skip-ahead (ray_tracer.cpp): scans the beam's
// candidates in key order while the key is below ts, and splits the supports the ray crosses
// into those starting before ts (early), from ts (late) and from farFrom >= ts (far, which
// the tracer sets aside). No branch per candidate.
// Two builds of the same operations, hence the same output: two lanes at a time on any x86-64
// (SSE2, or plain scalars elsewhere), four at a time where the CPU has AVX2 (picked at run
// time, so the default build still runs on any x86-64).
#include <cstddef>
#include <cstdint>

namespace k10 {

// A support starting before ts: its interval [t0, t1] (t0 clamped to 0), closest approach tc
// at squared distance h2.
struct EarlySupport {
    double t0, t1, tc, h2;
    uint32_t slot;
};
// A support starting at or beyond ts, with its half chord.
struct LateSupport {
    double tc, h2, half;
    uint32_t slot;
};

// A beam's candidates as plain arrays, padded to a multiple of 4 (ray_beam.hpp).
struct BeamLanes {
    const double *ox, *oy, *oz, *r2, *key;
    const uint32_t* slot;
    size_t count;
};

// Where the scan writes. Each array must have room for every candidate scanned (the padded
// count will do): every lane is written, then counted only if it qualifies.
struct ScanOutput {
    EarlySupport* early;
    LateSupport* late;
    LateSupport* far;
};
struct ScanCounts {
    size_t next;             // first candidate not scanned
    size_t early, late, far; // entries written to each array
};

// Scans blocks of 4 from `first` (a multiple of 4).
ScanCounts scanBeforeDepth(const BeamLanes& beam, size_t first, const double dir[3], double ts,
                           double farFrom, const ScanOutput& out);

// The two builds, for tests: two lanes at a time (any CPU), and four (false when this CPU or
// build has no AVX2; nothing is written then).
ScanCounts scanBeforeDepthPairs(const BeamLanes& beam, size_t first, const double dir[3], double ts,
                                double farFrom, const ScanOutput& out);
bool scanBeforeDepthQuads(const BeamLanes& beam, size_t first, const double dir[3], double ts,
                          double farFrom, const ScanOutput& out, ScanCounts& counts);

} // namespace k10
