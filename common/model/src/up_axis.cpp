#include "k10/model/up_axis.hpp"

#include "k10/util/input_error.hpp"

namespace k10 {

namespace {
constexpr const char* kNames[kUpAxisCount] = {"z", "y", "x", "-z", "-y", "-x"};
}

const char* upAxisName(UpAxis axis) {
    const unsigned code = unsigned(axis);
    return code < kUpAxisCount ? kNames[code] : "?";
}

bool upAxisFromName(const std::string& text, UpAxis& axis) {
    for (unsigned c = 0; c < kUpAxisCount; ++c)
        if (text == kNames[c]) {
            axis = UpAxis(c);
            return true;
        }
    return false;
}

UpAxis upAxisFromCode(unsigned code, const std::string& what) {
    if (code >= kUpAxisCount)
        throw InputError(what, "up axis code " + std::to_string(code) + " is not one of 0..5");
    return UpAxis(code);
}

} // namespace k10
