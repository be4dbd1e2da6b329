#pragma once
// The values of a model, checked when it is loaded: a file that decodes and hashes correctly
// may still carry values no builder writes (NaN or negative radii, 1e30 radii that make every
// ray cross every ball, parents that form a cycle). Such a model is bad input.
#include <string>

#include "k10/model/model.hpp"

namespace k10 {

// Throws InputError(path, "<what is wrong>") on the first value out of range: a grid with a
// zero dimension or a non-finite or non-positive spacing, a non-finite origin, a kernel factor
// or threshold that is not finite and positive, a ball centre that is not finite or lies
// farther than one grid diagonal outside the grid, a radius that is not finite and positive or
// exceeds the grid diagonal, a strength that is not finite and positive, a removed ball whose
// parent does not outlive it (the parent links must end at a survivor), or a relaxed value of a
// level that breaks the same rules.
void validateModel(const Model& model, const std::string& path);

} // namespace k10
