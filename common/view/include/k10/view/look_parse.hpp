#pragma once
// Parsing the look flags of k10-render (and later the display): --colour, --background, --light,
// --samples. Bad text throws InputError naming the flag and listing what is accepted.
#include <array>
#include <cstdint>
#include <string>

#include "k10/view/render_types.hpp"

namespace k10 {

// A colour: a name (clay, white, grey, black, red, green, blue, gold, sky, teal, rose, navy) or
// #RRGGBB (gamma-encoded, as on the web). Returns the gamma-encoded bytes.
std::array<uint8_t, 3> parseColour(const std::string& flag, const std::string& text);

// --colour: the object's colour, as linear albedo ("clay" is the default look).
LinearRgb parseObjectColour(const std::string& text);
// --background COLOUR or TOP:BOTTOM (a vertical gradient); writes the look's background.
void parseBackground(const std::string& text, LookSpec& look);
// --light camera | headlight | AZ,EL (degrees: the direction the key light comes from).
LightSpec parseLight(const std::string& text);
// --samples N, 1..kMaxSamples.
int parseSamples(int samples);

} // namespace k10
