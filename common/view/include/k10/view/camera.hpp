#pragma once
// The orbit camera shared by k10-render, the ray-tracer clients, the display and the POV-Ray
// export, so that the same --view gives the same image everywhere (pixel for pixel).
//
// Conventions (right-handed world, the view's `up` axis up, z unless --up says otherwise):
//  - the orbit frame (e1, e2, e3) is a right-handed permutation of the world axes with e3 = up
//    (z: x y z; y: z x y; x: y z x; -z: x -y -z; -y: z -x -y; -x: y -z -x); below, "x", "y" and
//    "z" are e1, e2 and e3, so a z-up view is exactly the world's axes;
//  - the camera orbits the centre of the grid's bounding box at distance
//    view.distance * (half the bounding-box diagonal); a pan moves that centre by
//    (panX * right + panY * up) * (half the diagonal), right and up being the image's axes;
//  - azimuth is measured from +x towards +y, elevation up from the xy plane (|elevation| < 90);
//  - ROLL turns the image's right and up about the line of sight, counter-clockwise by rollDeg
//    (after the orbit frame, before the pan);
//  - perspective with a fixed VERTICAL field of view of kVerticalFovDeg; the horizontal field
//    follows from the aspect ratio width / height (square pixels);
//  - pixel (x, y) is sampled at its centre (x + 0.5, y + 0.5); row 0 is the top of the image.
// The POV-Ray export (preprocess/pov_export) writes this camera as explicit location /
// direction / right / up vectors, so POV-Ray's rays are exactly these (masks agree 100 %).
#include <string>

#include "k10/model/grid_geometry.hpp"
#include "k10/util/vec3.hpp"
#include "k10/view/render_types.hpp"

namespace k10 {

inline constexpr double kVerticalFovDeg = 30.0;
inline constexpr double kMaxPan = 10.0; // |panX|, |panY| in bounding-sphere radii

struct Camera {
    Vec3 eye;
    Vec3 target;         // look-at point (bounding-box centre, moved by the pan)
    Vec3 forward;        // unit, eye -> target
    Vec3 right;          // unit, image +x direction
    Vec3 up;             // unit, image up direction (row 0 is up)
    double tanHalfV = 0; // tan(vertical fov / 2)
    double aspect = 1;   // width / height
    int width = 0, height = 0;
    double sceneRadius = 0; // bounding-sphere radius (half the bounding-box diagonal)

    // Unit direction of the primary ray through the centre of pixel (px, py).
    Vec3 rayDirection(int px, int py) const {
        const double sx = ((px + 0.5) / width * 2.0 - 1.0) * tanHalfV * aspect;
        const double sy = (1.0 - (py + 0.5) / height * 2.0) * tanHalfV;
        return normalize(forward + right * sx + up * sy);
    }
    // Horizontal field of view in degrees (what POV-Ray's `angle` expects).
    double horizontalFovDeg() const;
};

// Why a view is unusable (non-finite values, |elevation| >= 90, distance <= 0), or empty.
std::string viewProblem(const ViewSpec& view);
// Throws InputError for a bad view (non-finite values, |elevation| >= 90, distance <= 0) or a
// non-positive image size.
void validateView(const ViewSpec& view);
Camera makeCamera(const GridGeometry& grid, const ViewSpec& view, int width, int height);

// A vector given in the orbit frame of `up` (e1, e2, e3 above), in world coordinates.
Vec3 orbitToWorld(UpAxis up, const Vec3& local);
Vec3 worldToOrbit(UpAxis up, const Vec3& world); // the inverse
// The camera's directions for a view, as makeCamera sets them: unit vector from the orbit centre
// to the eye, and the image's right and up (roll applied).
void viewBasis(const ViewSpec& view, Vec3& toEye, Vec3& right, Vec3& up);

// The distance (bounding-sphere radii) at which the whole bounding box [lo, hi] is in the
// picture, seen from view's direction, up, roll and pan at width x height, with a margin of
// kFitMargin of the half field each side: what --view AZ,EL,fit (the tools' default) and F
// choose. At least kMinFitDistance.
inline constexpr double kFitMargin = 0.08, kMinFitDistance = 1.1;
double fitDistance(const Vec3& lo, const Vec3& hi, const ViewSpec& view, int width, int height);

} // namespace k10
