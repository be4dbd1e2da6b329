#pragma once
// Reading and writing MODEL.k10 files (proto/model.capnp). Errors are InputError naming the file.
#include <string>

#include "k10/model.hpp"

namespace k10 {

// Computes the content hash, stores it in model.contentHash and writes atomically.
void writeModel(Model& model, const std::string& path);
// Reads and validates (version, hash, array lengths, indices); throws InputError on bad files.
Model readModel(const std::string& path);
// Hex XXH3-64 of the model's content (everything but the hash itself).
std::string computeContentHash(const Model& model);

} // namespace k10
