#include "k10/preprocess/pyramid/pyramid_builder.hpp"

#include <algorithm>
#include <cmath>

#include "k10/preprocess/graph/spanning_graph.hpp"
#include "k10/preprocess/pyramid/blend_fit.hpp"
#include "k10/preprocess/pyramid/decimation_pyramid.hpp"
#include "k10/preprocess/pyramid/level_error.hpp"
#include "k10/preprocess/pyramid/potential_grid.hpp"
#include "k10/preprocess/pyramid/relaxation.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/timer.hpp"

namespace k10 {
namespace {

// Serialized bytes of the per-ball arrays and of one level (unpacked Cap'n Proto lists).
constexpr double kBytesPerBall = 5 * 4 + 2 + 4;
constexpr double kBytesPerEdge = 8;
constexpr double kBytesPerChanged = 24;
constexpr double kBytesPerLevel = 128;
// Levels with at most this share of level 0's balls are relaxed.
constexpr double kRelaxShare = 0.3;

} // namespace

PyramidTimings buildPyramid(Model& model, const BinaryVolume& object,
                            const Topology& objectTopology, const PyramidOptions& options) {
    PyramidTimings timings;
    const size_t n = model.balls.size();
    if (n == 0)
        throw InputError(model.source, "no balls to build a pyramid from");
    if (object.grid.dims != model.grid.dims)
        throw InputError(model.source, "object grid does not match the model grid");
    if (!(options.floorFraction >= 0 && options.floorFraction <= 1))
        throw InputError("--floor", "must lie in [0, 1]");
    model.topology = objectTopology;
    if (model.balls.strength.size() != n)
        model.balls.strength.assign(n, 1.0f);
    model.levels.resize(1);
    model.levels[0].changed.clear();
    model.removedAtLevel.assign(n, 1);
    model.parent.resize(n);
    for (size_t i = 0; i < n; ++i)
        model.parent[i] = uint32_t(i);

    // Spanning graph G0.
    Timer t;
    const SpanningGraph sg = buildSpanningGraph(model.balls, objectTopology.b1);
    model.levels[0].edgeA = sg.edgeA;
    model.levels[0].edgeB = sg.edgeB;
    timings.graph = t.elapsedMs();
    if (!options.quiet)
        spdlog::info(
            "graph: {} nodes, {} overlap edges, {} edges kept, {} components, cycle rank {} "
            "(object b1 = {}) in {:.0f} ms",
            n, sg.overlapEdges, sg.edgeA.size(), sg.components, sg.cycleRank(), objectTopology.b1,
            timings.graph);

    // Blend fit at level 0, then level 0's figures.
    t.reset();
    const BlendFit fit = fitBlend(object, model.balls);
    spdlog::debug("blend fit in {:.0f} ms", t.elapsedMs());
    model.kernel = fit.kernel;
    t.reset();
    PotentialGrid grid(object, model.kernel.radiusFactor, model.kernel.threshold);
    grid.build(model.balls);
    const double gridMs = t.elapsedMs();
    t.reset();
    const LevelErrorMeter meter(object);
    const double meterMs = t.elapsedMs();
    t.reset();
    LevelStats s0 = meter.measure(grid.surface());
    spdlog::debug("potential grid {:.0f} ms, error meter {:.0f} ms, level 0 errors {:.0f} ms",
                  gridMs, meterMs, t.elapsedMs());
    s0.primitives = uint32_t(n);
    s0.iouBeforeRelax = s0.iou;
    model.levels[0].stats = s0;
    if (!options.quiet)
        spdlog::info("blend fit: k = {:.3f}, eps = {:.3f}; level 0: {} balls, IoU {:.4f}, "
                     "Hausdorff {:.2f} vox, b0 {}, b1 {}",
                     fit.kernel.radiusFactor, fit.kernel.threshold, n, s0.iou, s0.hausdorffVox,
                     s0.b0, s0.b1);
    if (s0.b0 != objectTopology.b0 || s0.b1 != objectTopology.b1)
        spdlog::warn("level 0's blend surface has b0 = {}, b1 = {} but the object has b0 = {}, "
                     "b1 = {}; the pyramid keeps level 0's topology",
                     s0.b0, s0.b1, objectTopology.b0, objectTopology.b1);

    // File budget: everything above level 0 must stay under half of level 0's own size.
    const double level0Bytes =
        kBytesPerBall * double(n) + kBytesPerEdge * double(sg.edgeA.size()) + kBytesPerLevel + 512;
    const double budget = 0.45 * level0Bytes;
    double spent = 0;
    double relaxWorkSpent = 0;

    DecimationPyramid pyramid(model.balls, sg.edgeA, sg.edgeB);
    const size_t floorCount =
        std::max<size_t>(1, size_t(std::ceil(options.floorFraction * double(n))));
    double ratio = 0.65; // observed share of survivors per step, for the budget forecast
    while (pyramid.aliveCount() > floorCount && model.levels.size() < 60000) {
        const size_t alive = pyramid.aliveCount();
        size_t removals = options.removalsPerStep > 0 ? size_t(options.removalsPerStep)
                                                      : std::max<size_t>(1, alive * 3 / 10);
        removals = std::min(removals, alive - floorCount);
        t.reset();
        const DecimationPyramid::Step step = pyramid.decimate(grid, removals);
        const double decimateMs = t.elapsedMs();
        if (step.removed.empty())
            break; // topology or the graph forbids any further removal
        const uint16_t level = uint16_t(model.levels.size());
        for (size_t r = 0; r < step.removed.size(); ++r) {
            model.removedAtLevel[step.removed[r]] = level;
            model.parent[step.removed[r]] = step.parent[r];
        }
        Level lv;
        lv.stats.iouBeforeRelax = grid.iou();
        pyramid.edges(lv.edgeA, lv.edgeB);
        // The file stores a level's edges as their difference from the contraction of the
        // previous level's, which decimation's edges are: nothing to pay for them.
        spent += kBytesPerLevel;
        ratio = double(pyramid.aliveCount()) / double(alive);
        timings.pyramid += t.elapsedMs();

        double relaxMs = 0;
        // Relaxation is spent on the coarse levels, where it matters (paper §5): the fine ones
        // already follow the object within a voxel or two.
        if (options.relax && double(pyramid.aliveCount()) <= kRelaxShare * double(n)) {
            t.reset();
            const double q = std::min(0.95, ratio);
            // Levels still to come (this one included) at the observed survivor ratio.
            const double levelsLeft =
                1.0 + std::max(0.0, std::log(double(floorCount) / double(pyramid.aliveCount())) /
                                        std::log(std::max(0.05, q)));
            const double reserve = kBytesPerLevel * levelsLeft;
            // The changes the budget still allows are shared by this level and the coarser
            // ones in proportion to their balls (alive * q / (1 - q) for all those to come).
            // The level at the floor is the last: it gets all that is left.
            const bool last = pyramid.aliveCount() <= floorCount;
            const double futureBalls = last ? 0.0 : double(pyramid.aliveCount()) * q / (1 - q);
            const double allowance = (budget - spent - reserve) / kBytesPerChanged *
                                     double(pyramid.aliveCount()) /
                                     (double(pyramid.aliveCount()) + futureBalls);
            RelaxOptions ro;
            ro.maxChangedBalls = allowance > 0 ? size_t(allowance) : 0;
            if (options.relaxWork > 0) {
                // Half the work left is shared equally by the levels to come, half by their
                // balls: the finer levels have more balls to fit, the coarser ones larger balls
                // (each of their moves costs more) and larger errors.
                const double share = last ? 1.0
                                          : 0.5 / std::ceil(levelsLeft) +
                                                0.5 * double(pyramid.aliveCount()) /
                                                    (double(pyramid.aliveCount()) + futureBalls);
                ro.workBudget = std::max(1.0, (options.relaxWork - relaxWorkSpent) * share);
            }
            if (ro.maxChangedBalls > 0) {
                BallSet& values = pyramid.values();
                const RelaxResult rr = relaxLevel(grid, values, pyramid.alive(), ro);
                relaxWorkSpent += rr.work;
                spdlog::debug("relaxation of level {}: {} balls changed, work {:.3g} of {:.3g}",
                              level, rr.changed.size(), rr.work, ro.workBudget);
                for (uint32_t i : rr.changed)
                    lv.changed.push_back({i, values.x[i], values.y[i], values.z[i],
                                          values.radius[i], values.strength[i]});
                spent += kBytesPerChanged * double(rr.changed.size());
            }
            relaxMs = t.elapsedMs();
            timings.relax += relaxMs;
        }
        t.reset();
        LevelStats st = meter.measure(grid.surface());
        spdlog::debug("level {}: decimation {:.0f} ms ({} removed, {} measured, {} refused by "
                      "topology), relaxation {:.0f} ms, errors {:.0f} ms",
                      model.levels.size(), decimateMs, step.removed.size(), step.tries,
                      step.refused, relaxMs, t.elapsedMs());
        st.primitives = uint32_t(pyramid.aliveCount());
        st.iouBeforeRelax = lv.stats.iouBeforeRelax;
        lv.stats = st;
        timings.pyramid += t.elapsedMs();
        if (!options.quiet)
            spdlog::info("level {}: {} balls, IoU {:.4f} (before relaxation {:.4f}), Hausdorff "
                         "{:.2f} vox, b0 {}, b1 {}, {} relaxed",
                         level, st.primitives, st.iou, st.iouBeforeRelax, st.hausdorffVox, st.b0,
                         st.b1, lv.changed.size());
        if (st.b0 != s0.b0 || st.b1 != s0.b1) {
            // Cannot happen with simple-point guarded changes; refuse the level rather than
            // store a level with another topology.
            spdlog::error("level {} changed the topology (b0 {}, b1 {}); stopping the pyramid",
                          level, st.b0, st.b1);
            for (uint32_t v : step.removed) {
                model.removedAtLevel[v] = level; // they stay in every stored level
                model.parent[v] = v;
            }
            break;
        }
        model.levels.push_back(std::move(lv));
    }
    const uint16_t count = uint16_t(model.levels.size());
    for (size_t i = 0; i < n; ++i)
        if (model.removedAtLevel[i] >= count || pyramid.alive()[i]) {
            model.removedAtLevel[i] = count;
            model.parent[i] = uint32_t(i);
        }
    return timings;
}

} // namespace k10
