#pragma once
// The readers under test take paths: each input is written to one file in a private folder
// (made once per fuzzing process with mkdtemp, removed at exit).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace k10::fuzz {

struct PrivateFolder {
    std::string path;
    PrivateFolder() {
        const char* tmp = std::getenv("TMPDIR");
        path = std::string(tmp && *tmp ? tmp : "/tmp") + "/k10-fuzz-XXXXXX";
        if (!::mkdtemp(path.data()))
            std::abort();
    }
    ~PrivateFolder() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
};

inline const std::string& privateFolder() {
    static const PrivateFolder folder;
    return folder.path;
}

// Writes the bytes to FOLDER/input<extension> and returns that path.
inline std::string writeInput(const uint8_t* data, size_t size, const std::string& extension) {
    const std::string path = privateFolder() + "/input" + extension;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f)
        std::abort();
    if (size > 0 && std::fwrite(data, 1, size, f) != size)
        std::abort();
    std::fclose(f);
    return path;
}

} // namespace k10::fuzz
