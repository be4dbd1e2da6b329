// The model reader: a file must either load (and then every level can be taken out of it) or
// be refused with InputError.
#include "fuzz_input_file.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/util/input_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = k10::fuzz::writeInput(data, size, ".k10");
    try {
        const k10::Model m = k10::readModel(path);
        for (int l = 0; l < m.levelCount(); ++l)
            (void)m.levelBalls(l);
    } catch (const k10::InputError&) {
    }
    return 0;
}
