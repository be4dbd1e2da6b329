#pragma once
// Reading MODEL.k10 files (proto/model.capnp). Errors are InputError naming the file.
#include <string>

#include "k10/model/model.hpp"

namespace k10 {

// Reads and validates (version, hash, array lengths, indices); throws InputError on bad files.
Model readModel(const std::string& path);

} // namespace k10
