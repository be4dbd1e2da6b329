// k10-keygen: writes a CURVE key pair for a K10 server, client or display: BASE.key (both
// halves, mode 0600) and BASE.pub (the public half, to hand out or put on an allowlist).
#include <cstdio>

#include "k10/cli/run_main.hpp"
#include "k10/net/curve_keys.hpp"
#include "k10/util/input_error.hpp"

int main(int argc, char** argv) {
    CLI::App app{"K10 key generator: writes BASE.key (secret, mode 0600) and BASE.pub"};
    std::string base;
    bool printPublic = false;
    k10::LogFlags log;
    app.add_option("BASE", base, "path without extension of the pair to write")->required();
    app.add_flag("--print-public", printPublic,
                 "read BASE.key (refused when others can read it) and print its public key");
    k10::addLogFlags(app, log);
    return k10::runMain("k10-keygen", app, argc, argv, log, [&] {
        if (printPublic) {
            std::printf("%s\n", k10::readCurveKeyPair(base + ".key").publicKey.c_str());
            return 0;
        }
        if (!k10::curveAvailable())
            throw k10::InputError("k10-keygen", "this libzmq was built without CURVE");
        k10::CurveKeyPair keys = k10::generateCurveKeyPair();
        k10::writeCurveKeyPair(keys, base);
        std::printf("%s\n", keys.publicKey.c_str());
        return 0;
    });
}
