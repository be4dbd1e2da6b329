#pragma once
// "X,Y,Z"-style flag values (--dims, --spacing) as exactly N numbers.
#include <array>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "k10/util/input_error.hpp"

namespace k10 {

template <size_t N, class T> std::array<T, N> parseList(const std::string& text, const char* flag) {
    std::array<T, N> out{};
    std::stringstream in(text);
    std::string item;
    size_t n = 0;
    while (std::getline(in, item, ',')) {
        if (n >= N)
            break;
        try {
            size_t used = 0;
            if constexpr (std::is_integral_v<T>)
                out[n] = T(std::stoll(item, &used));
            else
                out[n] = T(std::stod(item, &used));
            if (used != item.size())
                throw std::invalid_argument(item);
        } catch (const std::exception&) {
            throw InputError(flag,
                             "'" + text + "' is not a list of " + std::to_string(N) + " numbers");
        }
        ++n;
    }
    if (n != N || std::getline(in, item))
        throw InputError(flag, "'" + text + "' is not a list of " + std::to_string(N) + " numbers");
    return out;
}

} // namespace k10
