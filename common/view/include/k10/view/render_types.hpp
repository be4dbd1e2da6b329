#pragma once
// The contract between the renderer core (common), k10-render, the ray-tracer clients and the
// image server: a tile job carries everything needed to render it, so clients stay stateless.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "k10/model/reference_distance.hpp"
#include "k10/model/up_axis.hpp"

namespace k10 {

enum class RenderMode : uint8_t { Blend = 0, Union = 1 };

// --view AZ,EL,DIST[,PANX,PANY[,ROLL]] and --up: degrees, degrees, distance in bounding-sphere
// radii, orbiting the centre of the model grid's bounding box around the `up` axis, that centre
// moved by the pan along the image's right and up directions (in bounding-sphere radii; 0, 0 by
// default), the camera then turned by ROLL degrees about its line of sight (counter-clockwise:
// the picture turns clockwise). The command-line tools fill DIST in (`fit`, their default) with
// fitDistance (k10/view/camera.hpp); the numbers below are the defaults of code that builds a
// ViewSpec itself.
struct ViewSpec {
    double azimuthDeg = 30.0;
    double elevationDeg = 20.0;
    double distance = 3.0;
    double panX = 0.0;
    double panY = 0.0;
    UpAxis up = UpAxis::Z;
    double rollDeg = 0.0;
};

// Colour of an RGB triple in linear light (0..1 per channel).
struct LinearRgb {
    double r = 0, g = 0, b = 0;
};

// Where the key light comes from: fixed to the camera above-left (the default look), from the
// eye (a headlight), or from a world direction (azimuth/elevation in degrees, as --view). The
// fill light stays fixed to the camera in every case.
enum class LightKind : uint8_t { Camera = 0, Headlight = 1, Direction = 2 };
struct LightSpec {
    LightKind kind = LightKind::Camera;
    double azimuthDeg = 0, elevationDeg = 0; // LightKind::Direction: where the light comes from
};

// What colours the object: its albedo, or (--colour-by level-error) the distance of each hit
// point to the exact object's surface (error_ramp.hpp), which needs the model's reference field.
enum class ColourBy : uint8_t { Albedo = 0, LevelError = 1 };

// How a shaded image looks (k10-render --colour, --background, --light, --colour-by). The
// defaults give the look every renderer had before these options, byte for byte.
struct LookSpec {
    LinearRgb albedo{0.78, 0.60, 0.46};         // object colour ("clay")
    uint8_t backgroundTop[3] = {41, 44, 52};    // gamma-encoded, row 0
    uint8_t backgroundBottom[3] = {41, 44, 52}; // last row; equal to the top: a plain colour
    LightSpec light;
    ColourBy colourBy = ColourBy::Albedo;
    bool operator==(const LookSpec& o) const {
        return albedo.r == o.albedo.r && albedo.g == o.albedo.g && albedo.b == o.albedo.b &&
               std::equal(backgroundTop, backgroundTop + 3, o.backgroundTop) &&
               std::equal(backgroundBottom, backgroundBottom + 3, o.backgroundBottom) &&
               light.kind == o.light.kind && light.azimuthDeg == o.light.azimuthDeg &&
               light.elevationDeg == o.light.elevationDeg && colourBy == o.colourBy;
    }
};

// Antialiasing: at most this many jittered samples per pixel (k10-render --samples).
inline constexpr int kMaxSamples = 256;

struct FrameSettings {
    int width = 512;
    int height = 512;
    ViewSpec view;
    double level = 0; // t in [0, L]: a stored level if integer, else a geomorph (level_morph.hpp)
    RenderMode mode = RenderMode::Blend;
    bool mask = false; // flat white object on black, no lights (comparable with POV-Ray pov-mask)
    // Which jittered sample pass to trace (sample_pass.hpp): 0 is the pixel centres, the image
    // every renderer made before antialiasing; passes 1..N-1 of a frame averaged with it
    // (SampleSum) give the --samples N image.
    int samplePass = 0;
    LookSpec look; // ignored by masks
    // look.colourBy == LevelError: the model's reference field (not owned; must be non-empty).
    const ReferenceDistance* reference = nullptr;
};

struct TileRect {
    int x0 = 0, y0 = 0; // top-left pixel in the frame
    int width = 0, height = 0;

    // True when the rectangle is non-empty and lies inside a frameWidth x frameHeight image.
    // In 64 bits: with values from the network, x0 + width can overflow an int (x0 near
    // INT_MAX would otherwise pass the check and address memory far outside the image).
    bool fitsIn(int frameWidth, int frameHeight) const {
        return width > 0 && height > 0 && x0 >= 0 && y0 >= 0 && int64_t(x0) + width <= frameWidth &&
               int64_t(y0) + height <= frameHeight;
    }
};

// Pixels are RGB8, rows top to bottom, stride = 3 * width of the tile.
using Pixels = std::vector<uint8_t>;

} // namespace k10
