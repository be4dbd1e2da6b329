#pragma once
// Bad input or usage: reported as one line on stderr naming the input, exit code 2.
#include <stdexcept>
#include <string>

namespace k10 {

class InputError : public std::runtime_error {
  public:
    InputError(const std::string& input, const std::string& problem)
        : std::runtime_error(input.empty() ? problem : input + ": " + problem) {}
};

} // namespace k10
