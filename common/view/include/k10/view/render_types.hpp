#pragma once
// The contract between the renderer core (common), k10-render, the ray-tracer clients and the
// image server: a tile job carries everything needed to render it, so clients stay stateless.
#include <cstdint>
#include <vector>

namespace k10 {

enum class RenderMode : uint8_t { Blend = 0, Union = 1 };

// --view AZ,EL,DIST[,PANX,PANY]: degrees, degrees, distance in bounding-sphere radii, orbiting
// the centre of the model grid's bounding box (z is up), that centre moved by the pan along the
// image's right and up directions (in bounding-sphere radii; 0, 0 by default).
struct ViewSpec {
    double azimuthDeg = 30.0;
    double elevationDeg = 20.0;
    double distance = 3.0;
    double panX = 0.0;
    double panY = 0.0;
};

struct FrameSettings {
    int width = 512;
    int height = 512;
    ViewSpec view;
    double level = 0; // t in [0, L]: a stored level if integer, else a geomorph (level_morph.hpp)
    RenderMode mode = RenderMode::Blend;
    bool mask = false; // flat white object on black, no lights (comparable with POV-Ray pov-mask)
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
