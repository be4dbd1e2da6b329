#pragma once
// Reading and writing MODEL.k10 files (proto/model.capnp). Errors are InputError naming the file.
#include <string>

#include "k10/model.hpp"

namespace k10 {

// Computes the content hash, stores it in model.contentHash and writes atomically.
void writeModel(Model& model, const std::string& path);
// Reads and validates (version, hash, array lengths, indices); throws InputError on bad files.
// Files that carry the older XXH3-64 hash are verified with it and come back with the BLAKE2b one.
Model readModel(const std::string& path);
// Hex BLAKE2b-256 (64 digits) of the model's content (everything but the hash itself): what the
// cluster compares and verifies fetched models against.
std::string computeContentHash(const Model& model);

} // namespace k10
