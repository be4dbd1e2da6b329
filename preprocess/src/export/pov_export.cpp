#include "k10/preprocess/export/pov_export.hpp"

#include <cmath>
#include <cstdio>
#include <ostream>

#include "k10/util/atomic_file.hpp"
#include "k10/util/input_error.hpp"
#include "k10/view/camera.hpp"
#include "k10/view/palette.hpp"

namespace k10 {
namespace {

std::string vec(const Vec3& v) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "<%.17g, %.17g, %.17g>", v.x, v.y, v.z);
    return buf;
}

} // namespace

void writePovScene(const Model& model, int level, const FrameSettings& settings,
                   const std::string& path) {
    if (level < 0 || level >= model.levelCount())
        throw InputError("level " + std::to_string(level),
                         "out of range: the model has levels 0.." +
                             std::to_string(model.levelCount() - 1));
    const Camera cam = makeCamera(model.grid, settings.view, settings.width, settings.height);
    const BallSet balls = model.levelBalls(level);
    const BlendKernel kernel = model.levelKernel(level);
    const double k = kernel.radiusFactor, eps = kernel.threshold;
    writeFileAtomically(path, [&](std::ostream& out) {
        out << "// K10 level " << level << " of " << model.source << ": " << balls.size()
            << " primitives, " << (settings.mode == RenderMode::Union ? "union" : "blend")
            << (settings.mask ? ", silhouette mask" : "") << "\n"
            << "// Render at +W" << settings.width << " +H" << settings.height
            << " without antialiasing to compare pixel for pixel with k10-render.\n"
            << "#version 3.7;\n"
            << "global_settings { assumed_gamma 1.0 ambient_light rgb <1, 1, 1> }\n";
        if (settings.mask) {
            out << "background { rgb <0, 0, 0> }\n";
        } else {
            const double b = 1.0 / 255.0;
            // kBackground is gamma-encoded; POV-Ray with assumed_gamma 1 and a PNG output
            // gamma of 2.2 would re-encode, so give the linear value.
            auto lin = [&](int c) { return std::pow(c * b, 2.2); };
            char buf[128];
            std::snprintf(buf, sizeof buf, "background { rgb <%.6f, %.6f, %.6f> }\n",
                          lin(kBackground[0]), lin(kBackground[1]), lin(kBackground[2]));
            out << buf;
        }
        // The camera is given by explicit vectors rather than look_at/angle: a primary ray is
        // direction + sx * right + sy * up with sx, sy in [-1/2, 1/2], exactly the k10 camera
        // (camera.hpp). Giving right along the world's true right side keeps the image from
        // being mirrored by POV-Ray's left-handed default.
        const double spanV = 2.0 * cam.tanHalfV, spanH = spanV * cam.aspect;
        out << "camera {\n  perspective\n  location " << vec(cam.eye) << "\n  direction "
            << vec(cam.forward) << "\n  right " << vec(cam.right * spanH) << "\n  up "
            << vec(cam.up * spanV) << "\n}\n";
        if (!settings.mask) {
            const double d = length(cam.eye - cam.target);
            const Vec3 key = cam.target + (-cam.forward + cam.up * 0.9 - cam.right * 0.7) * d;
            const Vec3 fill = cam.target + (-cam.forward - cam.up * 0.2 + cam.right * 0.9) * d;
            out << "light_source { " << vec(key) << " color rgb <0.85, 0.85, 0.85> }\n"
                << "light_source { " << vec(fill) << " color rgb <0.30, 0.30, 0.30> }\n";
        }
        char buf[160];
        if (settings.mode == RenderMode::Union) {
            out << "union {\n";
            for (size_t i = 0; i < balls.size(); ++i) {
                std::snprintf(buf, sizeof buf, "  sphere { <%.9g, %.9g, %.9g>, %.9g }\n",
                              double(balls.x[i]), double(balls.y[i]), double(balls.z[i]),
                              double(balls.radius[i]));
                out << buf;
            }
        } else {
            std::snprintf(buf, sizeof buf, "blob {\n  threshold %.9g\n", eps);
            out << buf;
            for (size_t i = 0; i < balls.size(); ++i) {
                std::snprintf(buf, sizeof buf, "  sphere { <%.9g, %.9g, %.9g>, %.9g, %.9g }\n",
                              double(balls.x[i]), double(balls.y[i]), double(balls.z[i]),
                              k * double(balls.radius[i]), double(balls.strength[i]));
                out << buf;
            }
        }
        if (settings.mask)
            out << "  texture { pigment { rgb <1, 1, 1> } finish { ambient 1 diffuse 0 "
                   "specular 0 } }\n";
        else
            out << "  texture { pigment { rgb <0.78, 0.60, 0.46> } finish { ambient 0.08 "
                   "diffuse 0.85 specular 0.35 roughness 0.02 } }\n";
        out << "}\n";
    });
}

} // namespace k10
