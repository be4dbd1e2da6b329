#pragma once
// The display's virtual trackball. Left drag is an arcball (Shoemake): the two cursor positions
// are lifted onto a unit sphere in front of the camera and the object turns by the rotation that
// carries one onto the other. The network camera is the orbit ViewSpec (azimuth, elevation,
// distance, around the view's up axis; k10/view/camera.hpp), so the rotation is applied to the eye
// direction and read back as azimuth/elevation; the roll an arcball could add has no place in an
// orbit and is dropped (the view's own --view roll is kept).
// Pan slides the orbit centre in the image plane (ViewSpec::panX/panY) so the object follows the
// cursor at the centre's depth and the newly visible parts are rendered; the wheel changes the
// distance.
#include "k10/util/vec3.hpp"
#include "k10/view/render_types.hpp"

namespace k10 {

// Unit quaternion (w, x, y, z) for rotations.
struct Quat {
    double w = 1, x = 0, y = 0, z = 0;
};
Quat quatBetween(const Vec3& from, const Vec3& to); // shortest rotation, inputs unit length
Vec3 rotate(const Quat& q, const Vec3& v);
Quat conjugate(const Quat& q);

// Lifts a point in normalised window coordinates (x right, y up, [-1, 1] over the shorter side)
// onto the arcball: the sphere inside radius 1, a hyperbolic sheet outside (Bell's trackball,
// continuous at the rim). Returns a unit vector in camera space (z towards the viewer).
Vec3 arcballPoint(double nx, double ny);

// Unit vector (world) from the orbit centre to the eye for a view, and back (in the orbit frame
// of `up`, k10/view/camera.hpp).
Vec3 eyeDirection(const ViewSpec& view);
ViewSpec viewFromEyeDirection(const Vec3& dir, double distance, UpAxis up = UpAxis::Z);

class Trackball {
  public:
    static constexpr double kMaxElevationDeg = 89.0;
    static constexpr double kMinDistance = 1.1, kMaxDistance = 50.0;

    explicit Trackball(ViewSpec home = {}) : home_(home), view_(home) {}
    const ViewSpec& view() const { return view_; }

    // Window pixel coordinates (x right, y down) and the window size.
    void rotate(double x0, double y0, double x1, double y1, int width, int height);
    void pan(double dx, double dy, int width, int height);
    void zoom(double wheelSteps); // positive: closer
    void reset();
    // F: the whole bounding box [lo, hi] in a width x height picture from the current direction
    // (pan cleared, up and roll kept).
    void fit(const Vec3& lo, const Vec3& hi, int width, int height);
    // A new home (the framed first view, once the model's box and up are known); also goes there.
    void setHome(const ViewSpec& home) { home_ = view_ = home; }
    const ViewSpec& home() const { return home_; }

  private:
    ViewSpec home_, view_;
};

} // namespace k10
