// k10-make-test-model: writes a generated model for the command-line tests (which must not
// depend on the benchmarks being built).
#include "k10/cli/run_main.hpp"
#include "k10/model/model_writer.hpp"
#include "k10/util/input_error.hpp"
#include "test_models.hpp"

int main(int argc, char** argv) {
    CLI::App app{"k10-make-test-model: a generated model file for tests"};
    std::string shape = "random", out;
    size_t balls = 1000;
    uint32_t seed = 1;
    k10::LogFlags log;
    app.add_option("--shape", shape, "random | ring")->capture_default_str();
    app.add_option("--balls", balls, "number of balls")->check(CLI::Range(1, 10000000));
    app.add_option("--seed", seed, "random seed (random)")->capture_default_str();
    app.add_option("-o,--output", out, "model file to write")->required();
    k10::addLogFlags(app, log);
    return k10::runMain("k10-make-test-model", app, argc, argv, log, [&] {
        k10::Model model;
        if (shape == "random")
            model = k10::test::randomBallsModel(balls, seed);
        else if (shape == "ring")
            model = k10::test::ringModel(balls);
        else
            throw k10::InputError("--shape " + shape, "expected random or ring");
        k10::writeModel(model, out);
        return 0;
    });
}
