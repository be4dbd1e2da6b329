#pragma once
// The content hash that names a model: the file stores it, readers and the cluster check it.
#include <string>

#include "k10/model/model.hpp"

namespace k10 {

// Hex XXH3-64 of the model's content (everything but the hash itself).
std::string computeContentHash(const Model& model);

} // namespace k10
