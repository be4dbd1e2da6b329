// k10-bench-render: times prepareLevel and whole frames of the renderer core.
//   k10-bench-render [MODEL.k10] [--levels 0,2 | --level L] [--balls 1000,3000,10000,50000]
//                    [--shape random|ring] [--sizes 512,1024] [--threads 2] [--frames 5]
//                    [--mode blend|union] [--view AZ,EL,DIST] [--samples N] [--save-model PATH]
// With a model and no level given it times level 0 and the level closest to 30 % of level 0's
// primitives (the "~30 % level"). Every line carries the load average, and a summary
// says how the frame time grew with the number of primitives.
// Without a model it generates ball sets of growing size filling the same volume (like finer
// and finer levels of one object), to show how the time grows with the number of primitives.
// --save-model writes the generated set (first --balls value) as a model file and exits: the
// POV-Ray cross-check and comparison scripts use it.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "k10/cli/run_main.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/model/model_writer.hpp"
#include "k10/render/frame_renderer.hpp"
#include "k10/render/ray_tracer.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"
#include "k10/view/look_parse.hpp"
#include "k10/view/sample_pass.hpp"
#include "k10/view/view_parse.hpp"
#include "test_models.hpp"

using namespace k10;

namespace {

// Process CPU time: on a shared machine wall time alone says little.
double cpuMs() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

std::vector<int> parseList(const std::string& s) {
    std::vector<int> v;
    size_t start = 0;
    while (start <= s.size()) {
        const size_t c = s.find(',', start);
        const std::string part = s.substr(start, c == std::string::npos ? c : c - start);
        if (!part.empty())
            v.push_back(std::stoi(part));
        if (c == std::string::npos)
            break;
        start = c + 1;
    }
    return v;
}

std::string loadAverage() {
    std::FILE* f = std::fopen("/proc/loadavg", "r");
    if (!f)
        return "?";
    char buf[64] = {};
    const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
    std::fclose(f);
    std::string s(buf, n);
    // The first three fields: 1, 5 and 15 minute averages.
    size_t cut = 0;
    for (int field = 0; field < 3 && cut != std::string::npos; ++field)
        cut = s.find(' ', cut + (field > 0));
    return s.substr(0, cut);
}

// One timed configuration, kept for the growth summary.
struct Figure {
    size_t primitives;
    int size;
    double meanMs, cpuMs;
};
std::vector<Figure> gFigures;

void benchModel(const Model& model, int level, const std::vector<int>& sizes, int frames,
                RenderMode mode, const ViewSpec& view, int samples) {
    // prepareLevel: best of a few runs (it is what a level change costs).
    double prepBest = 1e30;
    std::shared_ptr<const PreparedLevel> L;
    const double prepCpu0 = cpuMs();
    for (int i = 0; i < 5; ++i) {
        Timer t;
        L = prepareLevel(model, level);
        prepBest = std::min(prepBest, t.elapsedMs());
    }
    const double prepCpu = (cpuMs() - prepCpu0) / 5;
    for (int size : sizes) {
        FrameSettings fs;
        fs.width = fs.height = size;
        fs.view = view;
        fs.level = level;
        fs.mode = mode;
        auto frame = [&] {
            return samples > 1 ? renderFrameSamples(*L, fs, samples) : renderFrame(*L, fs);
        };
        frame(); // warm-up
        double best = 1e30, total = 0;
        const double cpu0 = cpuMs();
        for (int f = 0; f < frames; ++f) {
            Timer t;
            frame();
            const double ms = t.elapsedMs();
            best = std::min(best, ms);
            total += ms;
        }
        const double mean = total / frames;
        const double cpuPerFrame = (cpuMs() - cpu0) / frames;
        const double rays = double(size) * size * samples;
        std::printf("%-22s level %d  primitives %7zu  prepare %7.2f ms (cpu %6.2f)  %4dx%-4d  "
                    "frame %8.2f ms "
                    "(best %8.2f)  %6.2f Mrays/s  %6.1f fps (best %6.1f)  threads %d  cpu/frame "
                    "%8.2f ms  samples %d  load %s\n",
                    model.source.c_str(), level, primitiveCount(*L), prepBest, prepCpu, size, size,
                    mean, best, rays / (mean * 1000.0), 1000.0 / mean, 1000.0 / best, threadCount(),
                    cpuPerFrame, samples, loadAverage().c_str());
        gFigures.push_back({primitiveCount(*L), size, mean, cpuPerFrame});
        if (mode == RenderMode::Blend) {
            // What a ray does, from one more frame on this thread alone (the counters are per
            // thread): this is what grows with the level when the frame time does.
            const int threads = threadCount();
            setThreadCount(1);
            const BeamRayStats before = beamRayStats();
            frame();
            const BeamRayStats after = beamRayStats();
            setThreadCount(threads);
            const double rays = double(std::max<uint64_t>(1, after.rays - before.rays));
            const double hits = double(std::max<uint64_t>(1, after.hits - before.hits));
            std::printf("%-22s level %d  %4dx%-4d  per ray: candidates scanned %.1f, supports "
                        "crossed %.1f; kernels active at a hit %.1f\n",
                        model.source.c_str(), level, size, size,
                        double(after.scanned - before.scanned) / rays,
                        double(after.crossed - before.crossed) / rays,
                        double(after.activeAtHits - before.activeAtHits) / hits);
        }
        if (samples > 1) {
            // Side by side, frame by frame: one sample, the N passes traced together
            // (renderFrameSamples), and the N passes as separate frames summed (what the
            // cluster's progressive passes cost).
            double one = 0, together = 0, apart = 0;
            for (int f = 0; f < frames; ++f) {
                double c = cpuMs();
                renderFrame(*L, fs);
                one += cpuMs() - c;
                c = cpuMs();
                renderFrameSamples(*L, fs, samples);
                together += cpuMs() - c;
                c = cpuMs();
                SampleSum sum(fs.width, fs.height);
                for (int pass = 0; pass < samples; ++pass) {
                    FrameSettings p = fs;
                    p.samplePass = pass;
                    sum.addFrame(renderFrame(*L, p));
                }
                sum.resolve(samples);
                apart += cpuMs() - c;
            }
            std::printf("%-22s level %d  %4dx%-4d  samples %d: cpu per frame one sample %.2f ms, "
                        "passes together %.2f ms (%.2fx), passes apart %.2f ms (%.2fx)\n",
                        model.source.c_str(), level, size, size, samples, one / frames,
                        together / frames, together / one, apart / frames, apart / one);
        }
        std::fflush(stdout);
    }
}

int run(int argc, char** argv) {
    CLI::App app{"k10-bench-render: renderer core timings"};
    app.set_version_flag("--version", std::string("k10-bench-render ") + k10::k10Version());
    std::string modelPath, balls = "1000,3000,10000,50000", shape = "random", sizes = "512,1024",
                           mode = "blend", view = "30,20,2.2", savePath, levels;
    int level = -1, threads = 2, frames = 5, samples = 1;
    uint32_t seed = 1;
    app.add_option("model", modelPath, "MODEL.k10 (default: generated ball sets)");
    app.add_option("--level", level, "one level of the model");
    app.add_option("--levels", levels, "levels of the model, e.g. 0,2");
    app.add_option("--balls", balls, "generated set sizes");
    app.add_option("--shape", shape, "random | ring");
    app.add_option("--seed", seed);
    app.add_option("--sizes", sizes, "square image sizes");
    app.add_option("--threads", threads);
    app.add_option("--frames", frames);
    app.add_option("--mode", mode);
    app.add_option("--view", view);
    app.add_option("--save-model", savePath, "write the generated model and exit");
    app.add_option("--samples", samples, "antialiasing samples per pixel (renderFrameSamples)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "k10-bench-render: %s\n", e.what());
        return 2;
    }
    setupLogging("k10-bench-render", true);
    setThreadCount(std::max(1, threads));
    frames = std::max(1, frames);
    const RenderMode m = parseMode(mode);
    parseSamples(samples);
    const ViewSpec v = parseView(view);
    const std::vector<int> sz = parseList(sizes);
    auto generate = [&](size_t n) {
        if (shape == "ring")
            return test::ringModel(n);
        if (shape == "random")
            return test::randomBallsModel(n, seed);
        throw InputError("--shape " + shape, "expected random or ring");
    };
    if (!savePath.empty()) {
        Model model = generate(size_t(parseList(balls).at(0)));
        writeModel(model, savePath);
        return 0;
    }
    if (!modelPath.empty()) {
        const Model model = readModel(modelPath);
        std::vector<int> ls = parseList(levels);
        if (level >= 0)
            ls.push_back(level);
        if (ls.empty()) {
            // Level 0 and the level closest to 30 % of its primitives.
            const double target = 0.3 * double(model.levels.at(0).stats.primitives);
            int best = 0;
            for (int l = 1; l < model.levelCount(); ++l)
                if (std::fabs(double(model.levels[size_t(l)].stats.primitives) - target) <
                    std::fabs(double(model.levels[size_t(best)].stats.primitives) - target))
                    best = l;
            ls = {0, best};
        }
        for (int l : ls)
            benchModel(model, l, sz, frames, m, v, samples);
    } else {
        for (int n : parseList(balls))
            benchModel(generate(size_t(n)), 0, sz, frames, m, v, samples);
    }
    // Growth with the primitive count, per image size: first against last configuration.
    for (int size : sz) {
        const Figure *lo = nullptr, *hi = nullptr;
        for (const Figure& f : gFigures)
            if (f.size == size) {
                if (!lo || f.primitives < lo->primitives)
                    lo = &f;
                if (!hi || f.primitives > hi->primitives)
                    hi = &f;
            }
        if (lo && hi && hi->primitives > lo->primitives)
            std::printf("growth %dx%d: %.1fx the primitives (%zu -> %zu) took %.2fx the frame time "
                        "(%.2fx the cpu): exponent %.3f (cpu %.3f)\n",
                        size, size, double(hi->primitives) / double(lo->primitives), lo->primitives,
                        hi->primitives, hi->meanMs / lo->meanMs, hi->cpuMs / lo->cpuMs,
                        std::log(hi->meanMs / lo->meanMs) /
                            std::log(double(hi->primitives) / double(lo->primitives)),
                        std::log(hi->cpuMs / lo->cpuMs) /
                            std::log(double(hi->primitives) / double(lo->primitives)));
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const InputError& e) {
        std::fprintf(stderr, "k10-bench-render: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "k10-bench-render: internal error: %s\n", e.what());
        return 1;
    }
}
