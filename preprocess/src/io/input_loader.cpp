#include "k10/preprocess/io/input_loader.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "k10/preprocess/io/mesh_reader.hpp"
#include "k10/preprocess/io/synth_shapes.hpp"
#include "k10/preprocess/voxel/mesh_voxelizer.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/timer.hpp"

namespace k10 {

namespace {

// --label, --threshold and the raw layout select voxels of a volume: on a mesh or a built-in
// shape they would be silently ignored, so they are refused.
void rejectVolumeOptions(const std::string& input, const InputOptions& options, const char* kind) {
    const auto refuse = [&](const char* flag) {
        throw InputError(flag,
                         std::string("applies to volume inputs only; ") + input + " is a " + kind);
    };
    if (options.selection.label)
        refuse("--label");
    if (options.selection.threshold)
        refuse("--threshold");
    if (options.raw.dims || options.raw.spacing || !options.raw.type.empty())
        refuse("--dims/--type/--spacing");
}

} // namespace

LoadedInput loadInput(const std::string& input, const InputOptions& options) {
    LoadedInput out;
    Timer t;
    if (isSynthName(input)) {
        rejectVolumeOptions(input, options, "built-in shape");
        out.kind = "synth";
        out.object = makeSynthShape(input, options.resolution);
        out.voxelizeMs = t.elapsedMs();
    } else if (isMeshPath(input)) {
        rejectVolumeOptions(input, options, "mesh");
        out.kind = "mesh";
        const TriangleMesh mesh = readMesh(input);
        out.loadMs = t.elapsedMs();
        spdlog::info("{}: {} vertices, {} triangles", input, mesh.vertices.size(),
                     mesh.triangles.size());
        t.reset();
        out.object = voxelizeMesh(mesh, options.resolution, input);
        out.voxelizeMs = t.elapsedMs();
    } else if (isVolumePath(input)) {
        out.kind = "volume";
        out.object = readVolume(input, options.selection, options.raw);
        out.loadMs = t.elapsedMs();
    } else {
        throw InputError(input, "unknown input type (expected a volume .nrrd .nhdr .nii .nii.gz "
                                ".inr .inr.gz .mha .mhd .raw, a mesh .off .ply .obj .stl, or "
                                "synth:NAME)");
    }
    const auto& d = out.object.grid.dims;
    const size_t inside = out.object.countInside();
    if (inside == 0)
        throw InputError(input, "the object is empty (no voxel selected; check --label or "
                                "--threshold)");
    if (inside == out.object.inside.size())
        throw InputError(input, "the object fills every voxel of the grid: there is no background "
                                "(check --label or --threshold)");
    spdlog::info("{}: {} grid {}x{}x{}, spacing {:.4g} {:.4g} {:.4g}, {} voxels inside", input,
                 out.kind, d[0], d[1], d[2], out.object.grid.spacing[0], out.object.grid.spacing[1],
                 out.object.grid.spacing[2], inside);
    return out;
}

} // namespace k10
