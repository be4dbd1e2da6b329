#include "k10/model/model_writer.hpp"

#include <capnp/message.h>
#include <capnp/serialize.h>
#include <fmt/format.h>
#include <zlib.h>

#include "k10/model/level_edges.hpp"
#include "k10/model/model_hash.hpp"
#include "k10/proto/model.capnp.h"
#include "k10/util/atomic_file.hpp"
#include "k10/util/input_error.hpp"

namespace k10 {
namespace {

template <class T, class L> void fillList(L builder, const std::vector<T>& values) {
    for (size_t i = 0; i < values.size(); ++i)
        builder.set(unsigned(i), values[i]);
}

} // namespace

void writeModel(Model& m, const std::string& path) {
    // Levels >= 1 are written as differences from the contraction of the level above, and read
    // back in canonical form: keep them canonical here too, so the hash reads back the same.
    for (size_t li = 1; li < m.levels.size(); ++li) {
        EdgeList c = canonicalEdges(m.levels[li].edgeA, m.levels[li].edgeB);
        m.levels[li].edgeA = std::move(c.a);
        m.levels[li].edgeB = std::move(c.b);
    }
    if (m.removedAtLevel.size() != m.balls.size() || m.parent.size() != m.balls.size())
        throw InputError(path, "model to write has ball arrays of different lengths");
    for (const Level& l : m.levels)
        for (size_t e = 0; e < l.edgeA.size(); ++e)
            if (l.edgeA[e] >= m.balls.size() || l.edgeB[e] >= m.balls.size())
                throw InputError(path, "model to write has an edge index out of range");
    m.contentHash = computeContentHash(m);
    capnp::MallocMessageBuilder message;
    auto root = message.initRoot<proto::Model>();
    root.setFormatVersion(proto::MODEL_FORMAT_VERSION);
    root.setSource(m.source);
    root.setCreatedBy(m.createdBy);
    root.setUpAxis(m.upAxis);
    auto grid = root.initGrid();
    auto dims = grid.initDims(3);
    auto spacing = grid.initSpacing(3);
    auto origin = grid.initOrigin(3);
    for (unsigned a = 0; a < 3; ++a) {
        dims.set(a, uint32_t(m.grid.dims[a]));
        spacing.set(a, m.grid.spacing[a]);
        origin.set(a, m.grid.origin[a]);
    }
    auto kernel = root.initKernel();
    kernel.setRadiusFactor(m.kernel.radiusFactor);
    kernel.setThreshold(m.kernel.threshold);
    kernel.setFitted(m.kernel.fitted);
    const unsigned n = unsigned(m.balls.size());
    auto balls = root.initBalls();
    fillList(balls.initX(n), m.balls.x);
    fillList(balls.initY(n), m.balls.y);
    fillList(balls.initZ(n), m.balls.z);
    fillList(balls.initRadius(n), m.balls.radius);
    fillList(balls.initStrength(n), m.balls.strength);
    fillList(balls.initRemovedAtLevel(n), m.removedAtLevel);
    fillList(balls.initParent(n), m.parent);
    auto levels = root.initLevels(unsigned(m.levels.size()));
    for (unsigned li = 0; li < m.levels.size(); ++li) {
        const Level& l = m.levels[li];
        auto lb = levels[li];
        auto st = lb.initStats();
        st.setPrimitives(l.stats.primitives);
        st.setCoverage(l.stats.coverage);
        st.setIou(l.stats.iou);
        st.setHausdorffVox(l.stats.hausdorffVox);
        st.setHausdorffRel(l.stats.hausdorffRel);
        st.setB0(l.stats.b0);
        st.setB1(l.stats.b1);
        st.setIouBeforeRelax(l.stats.iouBeforeRelax);
        st.setMeasured(l.stats.measured);
        st.setNdevMean(l.stats.ndevMean);
        st.setNdevP95(l.stats.ndevP95);
        st.setAreaRatio(l.stats.areaRatio);
        st.setSurfaceMeasured(l.stats.surfaceMeasured);
        if (li == 0) {
            fillList(lb.initEdgeA(unsigned(l.edgeA.size())), l.edgeA);
            fillList(lb.initEdgeB(unsigned(l.edgeB.size())), l.edgeB);
        } else {
            const Level& above = m.levels[li - 1];
            const EdgeList expected =
                contractEdges(above.edgeA, above.edgeB, m.removedAtLevel, m.parent, int(li));
            EdgeList added, dropped;
            edgeDifference(expected, EdgeList{l.edgeA, l.edgeB}, added, dropped);
            fillList(lb.initEdgeA(unsigned(added.size())), added.a);
            fillList(lb.initEdgeB(unsigned(added.size())), added.b);
            fillList(lb.initDroppedA(unsigned(dropped.size())), dropped.a);
            fillList(lb.initDroppedB(unsigned(dropped.size())), dropped.b);
        }
        if (l.kernel.size() == 2) {
            auto k = lb.initKernel();
            k.setRadiusFactor(l.kernel[0]);
            k.setThreshold(l.kernel[1]);
            k.setFitted(true);
        } else if (!l.kernel.empty()) {
            throw InputError(path, "model to write has a level kernel that is not (k, eps)");
        }
        if (!l.strengths.empty())
            fillList(lb.initStrengths(unsigned(l.strengths.size())), l.strengths);
        auto ch = lb.initChanged(unsigned(l.changed.size()));
        for (unsigned c = 0; c < l.changed.size(); ++c) {
            ch[c].setIndex(l.changed[c].index);
            ch[c].setX(l.changed[c].x);
            ch[c].setY(l.changed[c].y);
            ch[c].setZ(l.changed[c].z);
            ch[c].setRadius(l.changed[c].radius);
            ch[c].setStrength(l.changed[c].strength);
        }
    }
    auto topo = root.initTopology();
    topo.setB0(m.topology.b0);
    topo.setB1(m.topology.b1);
    topo.setB2(m.topology.b2);
    root.setVoxelsInside(m.voxelsInside);
    if (!m.reference.empty()) {
        const ReferenceDistance& r = m.reference;
        auto ref = root.initReferenceDistance();
        fillList(ref.initDims(3), r.dims);
        fillList(ref.initOrigin(3), r.origin);
        fillList(ref.initSpacing(3), r.spacing);
        ref.setStep(r.step);
        ref.setRawBytes(r.codes.size());
        // A distance field changes slowly: the differences along x (each row from 0, modulo
        // 256) are mostly a few small values, which deflate packs several times tighter.
        std::vector<Bytef> deltas(r.codes.size());
        const size_t row = r.dims[0];
        for (size_t i = 0; i < r.codes.size(); ++i)
            deltas[i] = Bytef(uint8_t(r.codes[i]) - (i % row ? uint8_t(r.codes[i - 1]) : 0));
        uLongf packed = compressBound(uLong(deltas.size()));
        std::vector<Bytef> out(packed);
        if (compress2(out.data(), &packed, deltas.data(), uLong(deltas.size()), 9) != Z_OK)
            throw std::runtime_error("zlib cannot compress the reference distance field");
        ref.setCodes(kj::arrayPtr(out.data(), packed));
    }
    root.setContentHash(m.contentHash);
    writeFdAtomically(path, [&](int fd) {
        capnp::writeMessageToFd(fd, message);
        return true;
    });
}

} // namespace k10
