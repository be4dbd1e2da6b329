#include "k10/view/look_parse.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "k10/util/input_error.hpp"

namespace k10 {
namespace {

struct NamedColour {
    const char* name;
    uint8_t rgb[3];
};
// "clay" is the gamma encoding of the default albedo (0.78, 0.60, 0.46); the object colour
// maps it back to exactly that albedo.
constexpr NamedColour kColours[] = {
    {"clay", {228, 202, 179}}, {"white", {255, 255, 255}}, {"grey", {160, 160, 160}},
    {"gray", {160, 160, 160}}, {"black", {0, 0, 0}},       {"red", {200, 40, 36}},
    {"green", {60, 170, 70}},  {"blue", {50, 90, 200}},    {"gold", {230, 180, 60}},
    {"sky", {150, 190, 235}},  {"teal", {40, 150, 150}},   {"rose", {230, 150, 160}},
    {"navy", {20, 30, 70}},    {"slate", {41, 44, 52}},
};

std::string colourNames() {
    std::string s;
    for (const NamedColour& c : kColours)
        s += std::string(s.empty() ? "" : ", ") + c.name;
    return s;
}

int hexDigit(char c) {
    if (c >= '0' && c <= '9')
        return c - '0';
    c = char(std::tolower(static_cast<unsigned char>(c)));
    return c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
}

bool parseNumber(const std::string& s, double& v) {
    if (s.empty())
        return false;
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && std::isfinite(v);
}

} // namespace

std::array<uint8_t, 3> parseColour(const std::string& flag, const std::string& text) {
    std::string lower = text;
    for (char& c : lower)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    for (const NamedColour& c : kColours)
        if (lower == c.name)
            return {c.rgb[0], c.rgb[1], c.rgb[2]};
    if (lower.size() == 7 && lower[0] == '#') {
        std::array<uint8_t, 3> rgb{};
        bool ok = true;
        for (int i = 0; i < 3; ++i) {
            const int hi = hexDigit(lower[size_t(1 + 2 * i)]),
                      lo = hexDigit(lower[size_t(2 + 2 * i)]);
            ok = ok && hi >= 0 && lo >= 0;
            rgb[size_t(i)] = uint8_t(16 * std::max(hi, 0) + std::max(lo, 0));
        }
        if (ok)
            return rgb;
    }
    throw InputError(flag + " " + text,
                     "unknown colour: expected #RRGGBB or one of " + colourNames());
}

LinearRgb parseObjectColour(const std::string& text) {
    std::string lower = text;
    for (char& c : lower)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    if (lower == "clay")
        return LookSpec{}.albedo;
    const std::array<uint8_t, 3> c = parseColour("--colour", text);
    auto linear = [](uint8_t v) { return std::pow(v / 255.0, 2.2); };
    return {linear(c[0]), linear(c[1]), linear(c[2])};
}

void parseBackground(const std::string& text, LookSpec& look) {
    const size_t colon = text.find(':');
    const std::array<uint8_t, 3> top =
        parseColour("--background", colon == std::string::npos ? text : text.substr(0, colon));
    const std::array<uint8_t, 3> bottom =
        colon == std::string::npos ? top : parseColour("--background", text.substr(colon + 1));
    for (int i = 0; i < 3; ++i) {
        look.backgroundTop[i] = top[size_t(i)];
        look.backgroundBottom[i] = bottom[size_t(i)];
    }
}

LightSpec parseLight(const std::string& text) {
    LightSpec l;
    if (text == "camera")
        return l;
    if (text == "headlight") {
        l.kind = LightKind::Headlight;
        return l;
    }
    const size_t comma = text.find(',');
    double az = 0, el = 0;
    if (comma == std::string::npos || !parseNumber(text.substr(0, comma), az) ||
        !parseNumber(text.substr(comma + 1), el))
        throw InputError("--light " + text,
                         "expected camera, headlight or AZ,EL (degrees the light comes from)");
    if (std::fabs(el) > 90)
        throw InputError("--light " + text, "the elevation must lie in -90..90 degrees");
    l.kind = LightKind::Direction;
    l.azimuthDeg = az;
    l.elevationDeg = el;
    return l;
}

int parseSamples(int samples) {
    if (samples < 1 || samples > kMaxSamples)
        throw InputError("--samples " + std::to_string(samples),
                         "must be between 1 and " + std::to_string(kMaxSamples));
    return samples;
}

} // namespace k10
