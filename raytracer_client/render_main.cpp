// k10-render: renders one level of a model to a PNG (and/or a silhouette mask PGM) in one
// process, through the same tile function as the network ray-tracer clients.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "k10/cli/run_main.hpp"
#include "k10/model/level_morph.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/render/frame_renderer.hpp"
#include "k10/render/ray_tracer.hpp"
#include "k10/util/image_io.hpp"
#include "k10/util/input_error.hpp"
#include "k10/util/logging.hpp"
#include "k10/util/parallel_for.hpp"
#include "k10/util/timer.hpp"
#include "k10/view/error_ramp.hpp"
#include "k10/view/look_parse.hpp"
#include "k10/view/view_parse.hpp"

using namespace k10;

namespace {

// A bad output path is the user's input: report it before any work, with exit code 2.
void checkWritable(const std::string& path, const char* flag) {
    if (path.empty())
        return;
    std::filesystem::path dir = std::filesystem::path(path).parent_path();
    if (dir.empty())
        dir = ".";
    if (!std::filesystem::is_directory(dir) || ::access(dir.c_str(), W_OK) != 0)
        throw InputError(std::string(flag) + " " + path,
                         "its directory does not exist or is not writable");
}

struct RenderArgs {
    std::string modelPath, mode = "blend", size = "512x512", view, up, outPath, maskPath;
    std::string colour = "clay", background, light = "camera", colourBy = "none";
    double level = 0;
    int threads = 0, samples = 1;
    bool json = false;
};

// The image formats are fixed by the name's extension: a PNG under a .jpg name would mislead.
void checkExtension(const std::string& path, const char* flag, const char* extension,
                    const char* format) {
    if (path.empty())
        return;
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext != extension)
        throw InputError(std::string(flag) + " " + path, std::string("k10-render writes ") +
                                                             format + " only: name it *" +
                                                             extension);
}

int render(const RenderArgs& args) {
    const auto& [modelPath, mode, size, view, up, outPath, maskPath, colour, background, light,
                 colourBy, level, threads, samples, json] = args;
    FrameSettings fs;
    parseSize(size, fs.width, fs.height);
    const ViewRequest viewRequest = parseViewRequest(view, up);
    fs.mode = parseMode(mode);
    fs.level = level;
    parseSamples(samples);
    fs.look.albedo = parseObjectColour(colour);
    if (!background.empty())
        parseBackground(background, fs.look);
    fs.look.light = parseLight(light);
    if (colourBy != "none" && colourBy != "level-error")
        throw InputError("--colour-by " + colourBy, "expected none or level-error");
    if (threads < 0)
        throw InputError("--threads", "must be positive");
    if (threads > 0)
        setThreadCount(threads);
    if (outPath.empty() && maskPath.empty() && !json)
        throw InputError("--out IMAGE.png, --mask MASK.pgm or --json",
                         "none given, so the render would be written nowhere");
    checkExtension(outPath, "--out", ".png", "PNG");
    checkExtension(maskPath, "--mask", ".pgm", "binary PGM");
    checkWritable(outPath, "--out");
    checkWritable(maskPath, "--mask");

    Timer loadTimer;
    const Model model = readModel(modelPath);
    const double loadMs = loadTimer.elapsedMs();
    if (const std::string problem = levelProblem(model, level); !problem.empty())
        throw InputError(fmt::format("--level {}", level), problem);
    if (colourBy == "level-error") {
        // The distance to the exact object: the preprocess stores the object's distance field
        // (model format 4); older models have none.
        if (model.reference.empty())
            throw InputError("--colour-by level-error",
                             modelPath + " stores no reference distance field of the exact object "
                                         "(made before model format 4): rebuild it with "
                                         "k10-preprocess build");
        fs.look.colourBy = ColourBy::LevelError;
        fs.reference = &model.reference;
        spdlog::info("{}", levelErrorLegend(model.reference.step * 4));
    }
    fs.view = resolveView(viewRequest, UpAxis(model.upAxis), model.grid.boundsMin(),
                          model.grid.boundsMax(), fs.width, fs.height);
    Timer prepTimer;
    // A stored level goes through prepareLevel; a level in between through its geomorph.
    const auto prepared = isStoredLevel(level)
                              ? prepareLevel(model, int(level))
                              : prepareBalls(morphBalls(model, level), morphKernel(model, level),
                                             model.grid, int(std::floor(level)));
    const double prepareMs = prepTimer.elapsedMs();
    spdlog::info("{}: level {} with {} primitives prepared in {:.1f} ms", modelPath, level,
                 primitiveCount(*prepared), prepareMs);

    double traceMs = 0;
    size_t rays = 0;
    const int samplesPerPixel = samples; // a named copy: clang 14 lambdas take no bindings
    auto render = [&](bool mask) {
        FrameSettings s = fs;
        s.mask = mask;
        Timer t;
        // Masks stay one sample per pixel: they are compared with POV-Ray's.
        Pixels px = mask ? renderFrame(*prepared, s) : renderFrameSamples(*prepared, s, samplesPerPixel);
        traceMs += t.elapsedMs();
        rays += size_t(fs.width) * size_t(fs.height) * size_t(mask ? 1 : samplesPerPixel);
        return px;
    };
    if (!maskPath.empty()) {
        const Pixels px = render(true);
        std::vector<uint8_t> gray(size_t(fs.width) * size_t(fs.height));
        for (size_t i = 0; i < gray.size(); ++i)
            gray[i] = px[3 * i];
        writePgm(maskPath, fs.width, fs.height, gray);
    }
    if (!outPath.empty() || maskPath.empty()) {
        const Pixels px = render(false);
        if (!outPath.empty())
            writePng(outPath, fs.width, fs.height, px);
    }
    const double mrays = traceMs > 0 ? double(rays) / (traceMs * 1000.0) : 0.0;
    spdlog::info("traced {} rays in {:.1f} ms ({:.2f} Mrays/s, {} threads)", rays, traceMs, mrays,
                 threadCount());
    if (json) {
        nlohmann::json j;
        j["trace_ms"] = traceMs;
        j["rays"] = rays;
        j["mrays_per_s"] = mrays;
        j["primitives"] = primitiveCount(*prepared);
        if (isStoredLevel(level))
            j["level"] = int(level);
        else
            j["level"] = level;
        j["size"] = {fs.width, fs.height};
        j["mode"] = mode;
        j["view"] = {fs.view.azimuthDeg, fs.view.elevationDeg, fs.view.distance,
                     fs.view.panX,       fs.view.panY,         fs.view.rollDeg};
        j["up"] = upAxisName(fs.view.up);
        j["threads"] = threadCount();
        j["samples"] = samples;
        j["colour_by"] = colourBy;
        j["prepare_ms"] = prepareMs;
        j["load_ms"] = loadMs;
        std::printf("%s\n", j.dump().c_str());
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"k10-render: ray trace one level of a K10 model"};
    RenderArgs a;
    LogFlags log;
    app.add_option("model", a.modelPath, "MODEL.k10")->required();
    app.add_option("--level", a.level,
                   "level of detail: 0 = finest .. L = coarsest, any real in between (geomorph)");
    app.add_option("--mode", a.mode, "blend (implicit surface) or union (exact union of balls)");
    app.add_option("--size", a.size, "image size WxH");
    app.add_option("--view", a.view,
                   "AZ,EL,DIST[,PANX,PANY[,ROLL]]: degrees, degrees, bounding-sphere radii or fit "
                   "(default 30,20,fit: the whole object in the picture)");
    app.add_option("--up", a.up, "x|y|z|-x|-y|-z (default: the model's, y for meshes, else z)");
    app.add_option("--out", a.outPath, "shaded image (PNG)");
    app.add_option("--mask", a.maskPath, "silhouette mask (binary PGM, white object on black)");
    app.add_option("--threads", a.threads, "worker threads (default: all cores)");
    app.add_option("--samples", a.samples,
                   "jittered samples per pixel of the shaded image (1.." +
                       std::to_string(kMaxSamples) + ", default 1)");
    app.add_option("--colour,--color", a.colour, "object colour: a name or #RRGGBB (clay)");
    app.add_option("--background", a.background,
                   "background: COLOUR or TOP:BOTTOM (vertical gradient)");
    app.add_option("--light", a.light, "key light: camera, headlight or AZ,EL (degrees)");
    app.add_option("--colour-by,--color-by", a.colourBy, "none or level-error");
    app.add_flag("--json", a.json, "print timings as one JSON object on stdout");
    addLogFlags(app, log);
    app.callback([&] { log.quiet = log.quiet || a.json; }); // stdout is the JSON
    return runMain("k10-render", app, argc, argv, log, [&] { return render(a); });
}
