#include "k10/preprocess/export/model_export.hpp"

#include <fmt/format.h>
#include <ostream>

#include "k10/preprocess/voxel/ball_rasterizer.hpp"
#include "k10/util/atomic_file.hpp"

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

void exportUnionNrrd(const Model& model, int level, const std::string& path) {
    const BinaryVolume v = rasterizeBallUnion(model.grid, model.levelBalls(level));
    const auto& g = model.grid;
    writeFileAtomically(path, [&](std::ostream& out) {
        out << "NRRD0004\n# union of the balls of level " << level << " of " << model.source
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

} // namespace k10
