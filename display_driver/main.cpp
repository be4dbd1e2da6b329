// k10-display: the display driver (paper §5). A window with the virtual trackball, or
// --headless to render an orbit into PNG files.
#include <cmath>

#include "k10/cli/run_main.hpp"
#include "k10/display/display_options.hpp"
#include "k10/net/endpoint.hpp"
#include "k10/net/messaging.hpp"
#include "k10/util/input_error.hpp"
#include "k10/view/look_parse.hpp"
#include "k10/view/view_parse.hpp"

int main(int argc, char** argv) {
    CLI::App app{"K10 display driver: a trackball window (or --headless orbit) fed by the image "
                 "server"};
    k10::DisplayOptions opt;
    std::string size = "512x512", view, up, mode = "blend";
    k10::LogFlags log;
    app.add_option("--server", opt.server, "the image server's display endpoint")->required();
    app.add_option("--size", size, "image size WxH")->capture_default_str();
    app.add_option("--level", opt.level,
                   "level of detail to start with: 0 = finest .. L = coarsest, any real in between")
        ->capture_default_str();
    auto* fps = app.add_option("--fps", opt.fps,
                               "frames/s held while the camera moves, choosing the level and "
                               "resolution (window default 30; headless: drive the orbit so)");
    app.add_option("--mode", mode, "blend or union")->capture_default_str();
    auto* samples = app.add_option(
        "--samples", opt.samples,
        "jittered samples per pixel the still image converges to, one pass at a time (1.." +
            std::to_string(k10::kMaxSamples) + "; 1: off; window default 8, headless 1)");
    std::string colour = "clay", background, light = "camera";
    app.add_option("--colour,--color", colour, "object colour: a name or #RRGGBB (clay)");
    app.add_option("--background", background,
                   "background: COLOUR or TOP:BOTTOM (vertical gradient)");
    app.add_option("--light", light, "key light: camera, headlight or AZ,EL (degrees)");
    std::string colourBy = "none";
    app.add_option("--colour-by,--color-by", colourBy,
                   "none or level-error (each point tinted by its distance to the exact object; "
                   "the model must store its reference field)");
    app.add_option("--view", view,
                   "first view AZ,EL,DIST[,PANX,PANY[,ROLL]], DIST in bounding-sphere radii or fit "
                   "(default 30,20,fit: the whole object in the picture)");
    app.add_option("--up", up, "x|y|z|-x|-y|-z (default: the model's, y for meshes, else z)");
    app.add_flag("--headless", opt.headless, "no window: render an orbit into --out");
    auto* framesOption =
        app.add_option("--frames", opt.frames,
                       "views of the orbit written to --out (headless; in the window too when "
                       "given)")
            ->capture_default_str();
    app.add_option("--record", opt.recordPath,
                   "FILE.mp4: record the window as shown (V toggles), or the headless orbit, "
                   "through ffmpeg");
    app.add_option("--record-fps", opt.recordFps, "frames per second of --record")
        ->capture_default_str();
    app.add_option("--out", opt.outDir, "headless output folder (also where P saves screenshots)");
    app.add_option("--frame-timeout", opt.frameTimeoutS, "headless: seconds allowed per frame")
        ->capture_default_str();
    app.add_option("--supersede-after", opt.supersedeAfter,
                   "headless test aid: request a decoy view first and replace it after this many "
                   "tiles");
    bool insecure = false;
    app.add_flag("--insecure", insecure, "allow a server beyond loopback, unencrypted");
    std::string encoding = "lz4";
    app.add_option("--encoding", encoding,
                   "tile encoding to ask for: lz4 or rgb8 (raw; always accepted too)")
        ->capture_default_str();
    std::string keyFile, serverKeyFile;
    app.add_option("--key", keyFile, "CURVE: this display's key pair (k10-keygen BASE: BASE.key)");
    app.add_option("--server-key", serverKeyFile, "CURVE: the server's public key (BASE.pub)");
    k10::addLogFlags(app, log);
    return k10::runMain("k10-display", app, argc, argv, log, [&] {
        k10::keepFreedMessageMemory();
        k10::parseSize(size, opt.width, opt.height);
        opt.homeRequest = k10::parseViewRequest(view, up);
        opt.framesGiven = framesOption->count() > 0;
        if (opt.recordFps < 1 || opt.recordFps > 240)
            throw k10::InputError("--record-fps", "must be in 1..240");
        if (!opt.recordPath.empty()) {
            const std::string why = k10::recordingProblem(opt.recordPath, opt.outDir);
            if (!why.empty())
                throw k10::InputError("--record " + opt.recordPath, why);
        }
        if (mode == "union")
            opt.mode = k10::RenderMode::Union;
        else if (mode != "blend")
            throw k10::InputError("--mode", "expected blend or union");
        if (samples->count())
            k10::parseSamples(opt.samples);
        else
            opt.samples = opt.headless ? 1 : 8;
        opt.look.albedo = k10::parseObjectColour(colour);
        if (!background.empty())
            k10::parseBackground(background, opt.look);
        opt.look.light = k10::parseLight(light);
        if (colourBy == "level-error")
            opt.look.colourBy = k10::ColourBy::LevelError;
        else if (colourBy != "none")
            throw k10::InputError("--colour-by " + colourBy, "expected none or level-error");
        if (!(opt.level >= 0) || !std::isfinite(opt.level))
            throw k10::InputError("--level", "must be a number >= 0");
        if (fps->count() && (!(opt.fps > 0) || !std::isfinite(opt.fps) || opt.fps > 1000))
            throw k10::InputError("--fps", "must be a number of frames per second in (0, 1000]");
        if (!fps->count() && !opt.headless)
            opt.fps = 30;
        opt.encodings = k10::parseEncodingList(encoding, "--encoding");
        opt.keys = k10::loadPeerKeys(keyFile, serverKeyFile);
        k10::checkEndpoint(opt.server, "--server",
                           {.bind = false,
                            .allowRemote = insecure || opt.keys.enabled(),
                            .encrypted = opt.keys.enabled()});
        return opt.headless ? k10::runHeadless(opt) : k10::runWindow(opt);
    });
}
