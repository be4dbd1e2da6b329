#pragma once
// The content hash that names a model: the file stores it, readers and the cluster check it.
#include <cstddef>
#include <string>

#include "k10/model/model.hpp"

namespace k10 {

// Hex BLAKE2b-256 (64 digits, libsodium) of the model's content (everything but the hash
// itself): what the cluster compares and verifies fetched models against; a peer cannot make
// another model with the same hash.
std::string computeContentHash(const Model& model);

// Files written before the BLAKE2b hash carry a 16-digit XXH3-64 of the same bytes: readers
// verify such a file with this, then give the model its BLAKE2b hash.
constexpr size_t kLegacyHashDigits = 16;
std::string computeLegacyContentHash(const Model& model);

} // namespace k10
