// One volume or mesh reader (K10_FUZZ_EXTENSION picks the format): a file must either read or
// be refused with InputError; anything else (a crash, a sanitizer report, another exception
// escaping, a hang) is a bug.
#include <cstring>
#include <spdlog/spdlog.h>

#include "fuzz_input_file.hpp"
#include "k10/util/input_error.hpp"
#ifdef K10_FUZZ_VOLUME
#include "k10/preprocess/io/volume_reader.hpp"
#else
#include "k10/preprocess/io/mesh_reader.hpp"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const bool quiet = [] {
        spdlog::set_level(spdlog::level::off);
        return true;
    }();
    (void)quiet;
#ifdef K10_FUZZ_RAW
    // A headerless volume carries no layout: the first 4 bytes give it (dims 1..32, a type).
    if (size < 4)
        return 0;
    static const char* types[] = {"uint8",  "int8",  "uint16",  "int16",
                                  "uint32", "int32", "float32", "float64"};
    k10::RawVolumeSpec raw;
    raw.dims = std::array<int64_t, 3>{1 + data[0] % 32, 1 + data[1] % 32, 1 + data[2] % 32};
    raw.type = types[data[3] % 8];
    raw.bigEndian = data[3] & 8;
    data += 4;
    size -= 4;
#endif
    const std::string path = k10::fuzz::writeInput(data, size, K10_FUZZ_EXTENSION);
    try {
#ifdef K10_FUZZ_VOLUME
        k10::VolumeSelection select;
#ifdef K10_FUZZ_RAW
        k10::readVolume(path, select, raw);
#else
        k10::readVolume(path, select);
#endif
#else
        k10::readMesh(path);
#endif
    } catch (const k10::InputError&) {
    }
    return 0;
}
