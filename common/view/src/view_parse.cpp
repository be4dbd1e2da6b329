#include "k10/view/view_parse.hpp"

#include <cstdlib>
#include <vector>

#include "k10/util/input_error.hpp"
#include "k10/view/camera.hpp"

namespace k10 {
namespace {

bool parseNumber(const std::string& s, double& v) {
    if (s.empty())
        return false;
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size();
}

} // namespace

void parseSize(const std::string& text, int& width, int& height) {
    const size_t x = text.find_first_of("xX");
    double w = 0, h = 0;
    if (x == std::string::npos || !parseNumber(text.substr(0, x), w) ||
        !parseNumber(text.substr(x + 1), h) || w != double(long(w)) || h != double(long(h)))
        throw InputError("--size " + text, "expected WxH with integer width and height");
    if (w < 1 || h < 1 || w > 32768 || h > 32768)
        throw InputError("--size " + text, "width and height must be between 1 and 32768");
    width = int(w);
    height = int(h);
}

namespace {

ViewSpec parseViewText(const std::string& text, bool* fit) {
    std::vector<std::string> parts;
    size_t start = 0;
    for (;;) {
        const size_t comma = text.find(',', start);
        parts.push_back(text.substr(start, comma == std::string::npos ? comma : comma - start));
        if (comma == std::string::npos)
            break;
        start = comma + 1;
    }
    ViewSpec v;
    const bool fitted = fit && parts.size() >= 3 && parts[2] == "fit";
    if (fitted)
        *fit = true;
    if ((parts.size() != 3 && parts.size() != 5 && parts.size() != 6) ||
        !parseNumber(parts[0], v.azimuthDeg) || !parseNumber(parts[1], v.elevationDeg) ||
        (!fitted && !parseNumber(parts[2], v.distance)) ||
        (parts.size() >= 5 && (!parseNumber(parts[3], v.panX) || !parseNumber(parts[4], v.panY))) ||
        (parts.size() == 6 && !parseNumber(parts[5], v.rollDeg)))
        throw InputError("--view " + text,
                         std::string("expected AZ,EL,DIST[,PANX,PANY[,ROLL]] (degrees, degrees, ") +
                             (fit ? "radii or fit, " : "radii, ") + "radii, radii, degrees)");
    const std::string problem = viewProblem(v);
    if (!problem.empty())
        throw InputError("--view " + text, problem);
    return v;
}

} // namespace

ViewSpec parseView(const std::string& text) {
    return parseViewText(text, nullptr);
}

UpAxis parseUp(const std::string& text) {
    UpAxis up;
    if (!upAxisFromName(text, up))
        throw InputError("--up " + text, "expected x, y, z, -x, -y or -z");
    return up;
}

ViewRequest parseViewRequest(const std::string& viewText, const std::string& upText) {
    ViewRequest r;
    if (!viewText.empty()) {
        r.fit = false;
        r.view = parseViewText(viewText, &r.fit);
    }
    if (!upText.empty())
        r.up = parseUp(upText);
    return r;
}

ViewSpec resolveView(const ViewRequest& request, UpAxis modelUp, const Vec3& lo, const Vec3& hi,
                     int width, int height) {
    ViewSpec v = request.view;
    v.up = request.up.value_or(modelUp);
    if (request.fit)
        v.distance = fitDistance(lo, hi, v, width, height);
    return v;
}

RenderMode parseMode(const std::string& text) {
    if (text == "blend")
        return RenderMode::Blend;
    if (text == "union")
        return RenderMode::Union;
    throw InputError("--mode " + text, "expected blend or union");
}

} // namespace k10
