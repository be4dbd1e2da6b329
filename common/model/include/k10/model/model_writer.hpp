#pragma once
// Writing MODEL.k10 files (proto/model.capnp). Only the preprocess links the writer.
#include <string>

#include "k10/model/model.hpp"

namespace k10 {

// Computes the content hash, stores it in model.contentHash and writes atomically.
void writeModel(Model& model, const std::string& path);

} // namespace k10
