#pragma once
// Isotropic line probes of a blend surface, the sampler of the surface figures: D families of
// parallel lines, one per direction of a spherical Fibonacci set on the half sphere, each a square
// lattice of spacing s in the plane normal to its direction, shifted by a fixed offset. Where such
// lines cross a surface, the points are area-uniform samples of it (a patch is hit in proportion to
// |n . d| dA / s^2, whose mean over the directions is dA / (2 s^2): Cauchy-Crofton), and the
// surface's area is 2 s^2 crossings / D. Along a line the blend field is a piecewise quartic
// polynomial (one piece between consecutive support ends), so every crossing is found exactly
// (each root of f - eps where the sign changes), not only those a lattice would see.
#include <cstddef>
#include <vector>

#include "k10/preprocess/export/blend_field.hpp"
#include "k10/util/vec3.hpp"

namespace k10 {

struct ProbeLines {
    std::vector<Vec3> direction, e1, e2;  // per family: the lines' direction and the plane's axes
    std::vector<double> offsetU, offsetV; // per family: the lattice's shift, in units of spacing
    double spacing = 1;

    // Lines whose crossings with a surface of area `area` are about `crossings` (seed: another
    // set of offsets, for the figures' sampling spread).
    static ProbeLines forArea(double area, size_t crossings, size_t families = 128,
                              unsigned seed = 0);
    size_t families() const { return direction.size(); }
    // The area of a surface these lines cross `crossings` times.
    double areaOf(size_t crossings) const {
        return 2.0 * spacing * spacing * double(crossings) / double(families());
    }
};

struct SurfaceSample {
    Vec3 point;  // on f = eps
    Vec3 normal; // outward unit normal, -grad f / |grad f|
};

// Every crossing of the lines with the blend surface f = eps, by family, line and position along
// it (the same list on any thread count); crossings where the gradient vanishes are dropped.
std::vector<SurfaceSample> probeBlendSurface(const BlendField& field, const ProbeLines& lines);

} // namespace k10
