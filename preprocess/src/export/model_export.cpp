#include "k10/preprocess/export/model_export.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <ostream>

#include "k10/preprocess/export/blend_field.hpp"
#include "k10/preprocess/voxel/ball_rasterizer.hpp"
#include "k10/util/atomic_file.hpp"
#include "k10/util/parallel_for.hpp"

namespace k10 {

void exportBallsCsv(const Model& model, int level, const std::string& path) {
    std::vector<uint32_t> ids;
    const BallSet b = model.levelBalls(level, &ids);
    writeFileAtomically(path, [&](std::ostream& out) {
        out << "index,x,y,z,radius,strength\n";
        for (size_t i = 0; i < b.size(); ++i)
            out << fmt::format("{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", ids[i], b.x[i], b.y[i],
                               b.z[i], b.radius[i], b.strength[i]);
    });
}

void exportBallsPly(const Model& model, int level, const std::string& path) {
    const BallSet b = model.levelBalls(level);
    writeFileAtomically(path, [&](std::ostream& out) {
        out << "ply\nformat ascii 1.0\ncomment K10 balls of level " << level << " of "
            << model.source << "\nelement vertex " << b.size()
            << "\nproperty float x\nproperty float y\nproperty float z\nproperty float radius\n"
               "property float strength\nend_header\n";
        for (size_t i = 0; i < b.size(); ++i)
            out << fmt::format("{:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", b.x[i], b.y[i], b.z[i],
                               b.radius[i], b.strength[i]);
    });
}

namespace {

void writeMaskNrrd(const BinaryVolume& v, const std::string& what, const std::string& path) {
    const auto& g = v.grid;
    writeFileAtomically(path, [&](std::ostream& out) {
        out << "NRRD0004\n# " << what
            << " (K10)\ntype: uint8\ndimension: 3\nspace: 3D-right-handed\n"
            << fmt::format("sizes: {} {} {}\n", g.dims[0], g.dims[1], g.dims[2])
            << fmt::format("space directions: ({:.17g},0,0) (0,{:.17g},0) (0,0,{:.17g})\n",
                           g.spacing[0], g.spacing[1], g.spacing[2])
            << fmt::format("space origin: ({:.17g},{:.17g},{:.17g})\n", g.origin[0], g.origin[1],
                           g.origin[2])
            << "encoding: raw\n\n";
        out.write(reinterpret_cast<const char*>(v.inside.data()), std::streamsize(v.inside.size()));
    });
}

} // namespace

void exportUnionNrrd(const Model& model, int level, const std::string& path) {
    writeMaskNrrd(rasterizeBallUnion(model.grid, model.levelBalls(level)),
                  fmt::format("union of the balls of level {} of {}", level, model.source), path);
}

BinaryVolume revoxelizeBlend(const Model& model, int level) {
    const GridGeometry& g = model.grid;
    BinaryVolume v(g);
    const BlendKernel kernel = model.levelKernel(level);
    const BlendField field(model.levelBalls(level), kernel.radiusFactor, kernel.threshold);
    const double eps = field.threshold();
    const size_t slice = size_t(g.dims[0] * g.dims[1]);
    parallelFor(size_t(g.dims[2]), [&](size_t k0, size_t k1) {
        std::vector<double> f(slice);
        for (size_t k = k0; k < k1; ++k) {
            std::fill(f.begin(), f.end(), 0.0);
            const Vec3 o = g.voxelCentre(0, 0, int64_t(k));
            field.sampleSlice(o.z, o.x, o.y, g.spacing[0], g.spacing[1], g.dims[0], g.dims[1],
                              f.data());
            uint8_t* row = v.inside.data() + k * slice;
            for (size_t s = 0; s < slice; ++s)
                row[s] = f[s] >= eps;
        }
    });
    return v;
}

void exportBlendNrrd(const Model& model, int level, const std::string& path) {
    writeMaskNrrd(revoxelizeBlend(model, level),
                  fmt::format("blend surface f >= {:.9g} of level {} of {}",
                              model.levelKernel(level).threshold, level, model.source),
                  path);
}

} // namespace k10
