#pragma once
// Writes a file under a temporary name and renames it into place, so a failure never leaves a
// half-written output behind.
#include <functional>
#include <ostream>
#include <string>

namespace k10 {

// Calls write(stream) on a temporary file next to path, then renames it to path.
// Throws std::runtime_error (and removes the temporary) when writing fails.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Same, for a writer that needs a file descriptor (e.g. Cap'n Proto); write(fd) must return true.
void writeFdAtomically(const std::string& path, const std::function<bool(int fd)>& write);

} // namespace k10
