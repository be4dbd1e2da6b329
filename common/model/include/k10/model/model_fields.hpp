#pragma once
// The model's fields, listed once. visitModelFields(model, visit) calls
//   visit(name, field, inHash)
// for every stored field in the order the content hash reads them; `inHash` says whether the
// hash covers it (the geometry that renders: source, grid, kernel, balls, levels' survivors,
// edges and relaxed balls) or it is stored beside it (figures, provenance). Nested lists come
// as std::vector<Level> and std::vector<ChangedBall>; visitLevelFields and
// visitChangedBallFields list their members. The hash is computed from this list, and a unit
// test perturbs every listed field through a write and a read, so a field cannot be hashed but
// not stored, or stored but not read.
#include "k10/model/model.hpp"

namespace k10 {

enum class InHash : bool { No = false, Yes = true };

template <class L, class Visit> void visitLevelFields(L& level, Visit&& visit) {
    visit("stats.primitives", level.stats.primitives, InHash::Yes);
    visit("edgeA", level.edgeA, InHash::Yes);
    visit("edgeB", level.edgeB, InHash::Yes);
    visit("changed", level.changed, InHash::Yes);
    visit("kernel", level.kernel, InHash::Yes);       // hashed only when present (model_hash.cpp)
    visit("strengths", level.strengths, InHash::Yes); // the same
    visit("stats.coverage", level.stats.coverage, InHash::No);
    visit("stats.iou", level.stats.iou, InHash::No);
    visit("stats.hausdorffVox", level.stats.hausdorffVox, InHash::No);
    visit("stats.hausdorffRel", level.stats.hausdorffRel, InHash::No);
    visit("stats.iouBeforeRelax", level.stats.iouBeforeRelax, InHash::No);
    visit("stats.b0", level.stats.b0, InHash::No);
    visit("stats.b1", level.stats.b1, InHash::No);
    visit("stats.measured", level.stats.measured, InHash::No);
    visit("stats.ndevMean", level.stats.ndevMean, InHash::No);
    visit("stats.ndevP95", level.stats.ndevP95, InHash::No);
    visit("stats.areaRatio", level.stats.areaRatio, InHash::No);
    visit("stats.surfaceMeasured", level.stats.surfaceMeasured, InHash::No);
}

template <class C, class Visit> void visitChangedBallFields(C& c, Visit&& visit) {
    visit("index", c.index, InHash::Yes);
    visit("x", c.x, InHash::Yes);
    visit("y", c.y, InHash::Yes);
    visit("z", c.z, InHash::Yes);
    visit("radius", c.radius, InHash::Yes);
    visit("strength", c.strength, InHash::Yes);
}

// The reference distance field's members. The hash covers them when the field is present (it
// changes the pixels of --colour-by level-error) and adds nothing for an absent field, so the
// files written before it keep their hashes.
template <class R, class Visit> void visitReferenceFields(R& r, Visit&& visit) {
    visit("dims", r.dims, InHash::Yes);
    visit("origin", r.origin, InHash::Yes);
    visit("spacing", r.spacing, InHash::Yes);
    visit("step", r.step, InHash::Yes);
    visit("codes", r.codes, InHash::Yes);
}

template <class M, class Visit> void visitModelFields(M& m, Visit&& visit) {
    visit("source", m.source, InHash::Yes);
    for (int a = 0; a < 3; ++a) {
        visit("grid.dims", m.grid.dims[size_t(a)], InHash::Yes);
        visit("grid.spacing", m.grid.spacing[size_t(a)], InHash::Yes);
        visit("grid.origin", m.grid.origin[size_t(a)], InHash::Yes);
    }
    visit("kernel.radiusFactor", m.kernel.radiusFactor, InHash::Yes);
    visit("kernel.threshold", m.kernel.threshold, InHash::Yes);
    visit("balls.x", m.balls.x, InHash::Yes);
    visit("balls.y", m.balls.y, InHash::Yes);
    visit("balls.z", m.balls.z, InHash::Yes);
    visit("balls.radius", m.balls.radius, InHash::Yes);
    visit("balls.strength", m.balls.strength, InHash::Yes);
    visit("removedAtLevel", m.removedAtLevel, InHash::Yes);
    visit("parent", m.parent, InHash::Yes);
    visit("levels", m.levels, InHash::Yes);
    visit("reference", m.reference, InHash::Yes); // nothing hashed when absent
    visit("kernel.fitted", m.kernel.fitted, InHash::No);
    visit("topology.b0", m.topology.b0, InHash::No);
    visit("topology.b1", m.topology.b1, InHash::No);
    visit("topology.b2", m.topology.b2, InHash::No);
    visit("voxelsInside", m.voxelsInside, InHash::No);
    visit("createdBy", m.createdBy, InHash::No);
    visit("upAxis", m.upAxis, InHash::No); // a viewing convention, not geometry
}

} // namespace k10
