// The interactive display: a GLFW window showing the latest COMPLETE frame of the cluster (one
// camera pose, never tiles of two: a frame in progress stays off screen until its last tile),
// painted as one textured quad with legacy OpenGL (which Mesa's llvmpipe supports), driven by the
// virtual trackball, with the Dear ImGui HUD, help and messages over it (hud/), recordings
// through ffmpeg (record/) and, with --frames N, the orbit written to --out as in --headless.
#include <GLFW/glfw3.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <spdlog/spdlog.h>

#include "../hud/hud.hpp"
#include "../record/video_recorder.hpp"
#include "k10/display/display_link.hpp"
#include "k10/display/display_options.hpp"
#include "k10/display/level_budget.hpp"
#include "k10/display/trackball.hpp"
#include "k10/util/image_io.hpp"
#include "k10/util/input_error.hpp"
#include "orbit_log.hpp"

namespace k10 {

namespace {

using Clock = std::chrono::steady_clock;

struct WindowState {
    Trackball trackball;
    Hud* hud = nullptr;
    int button = -1; // GLFW mouse button held, -1 none
    double lastX = 0, lastY = 0;
    bool motion = false;  // the camera changed since the last request
    bool needFull = true; // a full-quality frame is due (level change, reset, start)
    Clock::time_point lastMotion = Clock::now();
    HudControls controls;
    int levelCount = 1;
    bool screenshot = false, toggleRecording = false;
    bool fit = false;      // F: frame the object from the current direction
    bool homeSet = false;  // the first view is framed once the server told the model's box
    bool orbiting = false; // --frames in the window: input waits until the orbit is written
    bool refresh = true;   // the window system asks for the window to be drawn again
};

WindowState* stateOf(GLFWwindow* w) {
    return static_cast<WindowState*>(glfwGetWindowUserPointer(w));
}

void onMouseButton(GLFWwindow* w, int button, int action, int) {
    WindowState& s = *stateOf(w);
    if (action == GLFW_PRESS) {
        if (s.orbiting || (s.hud && s.hud->wantsMouse()))
            return; // a click on the HUD is the HUD's
        s.button = button;
        glfwGetCursorPos(w, &s.lastX, &s.lastY);
    } else if (button == s.button) {
        s.button = -1;
    }
}

void onCursor(GLFWwindow* w, double x, double y) {
    WindowState& s = *stateOf(w);
    if (s.hud)
        s.hud->pointerAt(x, y);
    if (s.button < 0)
        return;
    int ww, wh;
    glfwGetWindowSize(w, &ww, &wh);
    if (s.button == GLFW_MOUSE_BUTTON_LEFT)
        s.trackball.rotate(s.lastX, s.lastY, x, y, ww, wh);
    else
        s.trackball.pan(x - s.lastX, y - s.lastY, ww, wh);
    s.lastX = x;
    s.lastY = y;
    s.motion = true;
    s.lastMotion = Clock::now();
}

void onScroll(GLFWwindow* w, double, double dy) {
    WindowState& s = *stateOf(w);
    if (s.orbiting || (s.hud && s.hud->wantsMouse()))
        return;
    s.trackball.zoom(dy);
    s.motion = true;
    s.lastMotion = Clock::now();
}

void onKey(GLFWwindow* w, int key, int, int action, int) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT)
        return;
    WindowState& s = *stateOf(w);
    if (s.hud && s.hud->wantsKeyboard())
        return;
    const float top = float(std::max(s.levelCount - 1, 0));
    switch (key) {
    case GLFW_KEY_Q:
    case GLFW_KEY_ESCAPE:
        glfwSetWindowShouldClose(w, 1);
        break;
    case GLFW_KEY_R:
        s.trackball.reset();
        s.needFull = true;
        break;
    case GLFW_KEY_F:
        s.fit = true;
        break;
    case GLFW_KEY_TAB:
        if (action == GLFW_PRESS)
            s.hud->toggle();
        break;
    case GLFW_KEY_LEFT_BRACKET:
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT:
        // Higher level numbers are coarser (fewer primitives).
        s.controls.level = std::min(top, std::floor(s.controls.level) + 1.0f);
        s.needFull = true;
        break;
    case GLFW_KEY_RIGHT_BRACKET:
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD:
        s.controls.level = std::max(0.0f, std::ceil(s.controls.level) - 1.0f);
        s.needFull = true;
        break;
    case GLFW_KEY_P:
        s.screenshot = true;
        break;
    case GLFW_KEY_V:
        if (action == GLFW_PRESS)
            s.toggleRecording = true;
        break;
    case GLFW_KEY_H:
        if (action == GLFW_PRESS) {
            std::fputs(kDisplayHelp, stdout), std::fflush(stdout);
            s.hud->toggleHelp();
        }
        break;
    default:
        break;
    }
}

// The picture as the window shows it (HUD included), rows top to bottom.
void readWindow(int width, int height, std::vector<uint8_t>& rgb, std::vector<uint8_t>& row) {
    rgb.resize(size_t(3) * width * height);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
    const size_t stride = size_t(3) * width;
    row.resize(stride);
    for (int y = 0; y < height / 2; ++y) { // OpenGL's row 0 is the bottom
        uint8_t* a = &rgb[size_t(y) * stride];
        uint8_t* b = &rgb[size_t(height - 1 - y) * stride];
        std::copy(a, a + stride, row.data());
        std::copy(b, b + stride, a);
        std::copy(row.data(), row.data() + stride, b);
    }
}

std::string nextFreeName(const std::filesystem::path& dir, const char* pattern, int& counter) {
    for (;; ++counter) {
        char name[64];
        std::snprintf(name, sizeof(name), pattern, counter);
        std::error_code ec;
        if (!std::filesystem::exists(dir / name, ec)) {
            ++counter;
            return (dir / name).string();
        }
    }
}

// The moving frame in flight and what the budget chose for it.
struct CoarseFrame {
    uint64_t request = 0;
    BudgetChoice choice;
    double fullPixels = 0;
    Clock::time_point sent;
};

// Builds the budget once the server named the levels, follows the user's level, and feeds it
// the display-side time of each completed moving frame.
void observeBudget(std::optional<LevelBudget>& budget, const DisplayLink& link, double userLevel,
                   double fps, CoarseFrame& coarse) {
    if (!budget && link.hasServerInfo() && !link.levels().empty()) {
        std::vector<uint32_t> primitives;
        for (const LevelInfo& l : link.levels())
            primitives.push_back(l.primitives);
        budget.emplace(LevelBudget::Config{.fps = fps}, primitives);
    }
    if (!budget)
        return;
    budget->setUserLevel(userLevel);
    if (coarse.request != 0 && link.lastCompleted().requestId == coarse.request) {
        budget->observe(coarse.choice, coarse.fullPixels, link.lastCompleted().displayMs);
        spdlog::debug("moving frame at level {:.2f}, scale {:.2f}: {:.1f} ms", coarse.choice.level,
                      coarse.choice.scale, link.lastCompleted().displayMs);
        coarse.request = 0;
    }
}

} // namespace

int runWindow(const DisplayOptions& opt) {
    if (!glfwInit())
        throw InputError("display", "cannot open a window (no X display?): use --headless");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 1);
    GLFWwindow* win = glfwCreateWindow(opt.width, opt.height, "K10", nullptr, nullptr);
    if (!win) {
        glfwTerminate();
        throw InputError("display", "cannot create an OpenGL 2.1 window");
    }
    glfwMakeContextCurrent(win);
    glfwSwapInterval(1);
    WindowState st;
    st.trackball = Trackball(opt.homeRequest.view);
    st.controls.level = float(opt.level);
    st.controls.mode = int(opt.mode);
    glfwSetWindowUserPointer(win, &st);
    glfwSetMouseButtonCallback(win, onMouseButton);
    glfwSetCursorPosCallback(win, onCursor);
    glfwSetScrollCallback(win, onScroll);
    glfwSetKeyCallback(win, onKey);
    glfwSetWindowRefreshCallback(win, [](GLFWwindow* w) { stateOf(w)->refresh = true; });
    auto hud = std::make_unique<Hud>(win); // after ours: ImGui chains to them
    st.hud = hud.get();
    std::fputs(kDisplayHelp, stdout);
    std::fflush(stdout);

    DisplayLink link(opt.server, opt.encodings, opt.keys);
    GLuint tex = 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    int texW = 0, texH = 0;
    uint64_t shownSerial = 0; // the complete frame (or sample pass) on screen

    bool coarseInFlight = false, requestDone = true;
    std::optional<LevelBudget> budget;
    CoarseFrame coarse;
    uint64_t refineRequest = 0; // the full-quality frame that follows a motion
    Clock::time_point motionStopped;
    uint64_t lastRequest = 0;
    Clock::time_point lastRequestTime = Clock::now(), lastTitle = Clock::now();
    Clock::time_point lastHudLog = Clock::now();
    Clock::time_point lastDraw = Clock::now();
    int drawnW = 0, drawnH = 0;
    bool newImage = false;
    std::deque<Clock::time_point> completions;
    int screenshots = 0, recordings = 0;
    const auto stillAfter = std::chrono::duration<double>(opt.refineDelayS * 0.25);
    const std::filesystem::path outDir = opt.outDir.empty() ? "." : opt.outDir;

    VideoRecorder recorder;
    bool recordAtStart = !opt.recordPath.empty();
    Clock::time_point recordStart;
    std::vector<uint8_t> readBack, rowScratch;

    // --frames N: the orbit of the headless mode, shown and written, before the interaction.
    std::unique_ptr<OrbitLog> orbit;
    int orbitNext = 0;
    uint64_t orbitRequest = 0;
    FrameSettings orbitSettings;
    if (opt.framesGiven) {
        if (opt.outDir.empty())
            throw InputError("--frames", "writing an orbit needs an output folder (--out)");
        if (opt.frames < 1 || opt.frames > 100000)
            throw InputError("--frames", "must be >= 1");
        orbit = std::make_unique<OrbitLog>(opt.outDir, "", opt.recordFps);
        st.orbiting = true;
    }
    Clock::time_point orbitStart = Clock::now();

    uint64_t passes = 0, framesDrawn = 0;
    while (!glfwWindowShouldClose(win)) {
        ++passes;
        glfwPollEvents();
        if (link.poll(st.button >= 0 ? 1 : 4)) {
            if (link.lastCompleted().settings.samplePass == 0) // later passes: the same frame
                completions.push_back(Clock::now());
            requestDone = true;
            if (refineRequest != 0 && link.lastCompleted().requestId == refineRequest) {
                const ViewSpec& v = st.trackball.view();
                spdlog::info(
                    "refined to full quality {:.0f} ms after the motion stopped (view "
                    "{:.2f},{:.2f},{:.2f},{:.3f},{:.3f})",
                    std::chrono::duration<double, std::milli>(Clock::now() - motionStopped).count(),
                    v.azimuthDeg, v.elevationDeg, v.distance, v.panX, v.panY);
                refineRequest = 0;
            }
        }
        if (link.lastCompleted().requestId == lastRequest)
            requestDone = true;
        if (link.hasServerInfo() && !link.levels().empty()) {
            st.levelCount = int(link.levels().size());
            st.controls.level = std::clamp(st.controls.level, 0.0f, float(st.levelCount - 1));
        }
        observeBudget(budget, link, double(st.controls.level), opt.fps, coarse);
        if (auto r = link.takeRejection()) {
            spdlog::warn("frame refused: {}", *r);
            hud->message("frame refused: " + *r);
        }

        int fbw, fbh;
        glfwGetFramebufferSize(win, &fbw, &fbh);
        fbw = std::max(fbw, 1);
        fbh = std::max(fbh, 1);
        const ModelFrame& space = link.modelFrame();
        if (!st.homeSet && link.hasServerInfo()) {
            st.trackball.setHome(
                resolveView(opt.homeRequest, space.up, space.boundsMin, space.boundsMax, fbw, fbh));
            st.homeSet = true;
            st.needFull = true;
            orbitStart = Clock::now();
        }
        if (st.fit && st.homeSet) {
            st.trackball.fit(space.boundsMin, space.boundsMax, fbw, fbh);
            st.needFull = true;
        }
        st.fit = false;

        auto now = Clock::now();
        // The slider's level is continuous: between stored levels the clients render a geomorph.
        const double level = std::clamp(double(st.controls.level), 0.0, double(st.levelCount - 1));
        FrameSettings s;
        s.width = fbw;
        s.height = fbh;
        s.level = level;
        s.mode = st.controls.mode == 1 ? RenderMode::Union : RenderMode::Blend;
        s.view = st.trackball.view();
        s.look = opt.look;
        bool still = now - st.lastMotion > stillAfter;
        if (!st.homeSet) {
            // Nothing to ask for before the model's box is known.
        } else if (orbit) {
            if (orbitRequest != 0 && link.lastCompleted().requestId == orbitRequest &&
                link.lastCompleted().converged()) {
                orbit->add(orbitNext++, orbitSettings, link.lastCompleted(), link.completedImage());
                orbitRequest = 0;
            }
            if (orbitNext >= opt.frames) {
                orbit->finish({{"superseded_frames", 0},
                               {"stale_tiles_after_start", link.staleTilesAfterStart()},
                               {"server_dropped_tiles", link.lastCompleted().droppedTotal},
                               {"undecodable_tiles", link.undecodableTiles()},
                               {"total_ms",
                                std::chrono::duration<double, std::milli>(Clock::now() - orbitStart)
                                    .count()}});
                hud->message(std::to_string(opt.frames) + " frames written to " + opt.outDir);
                orbit.reset();
                st.orbiting = false;
                st.needFull = true;
            } else if (orbitRequest == 0) {
                orbitSettings = s;
                orbitSettings.width = opt.width; // the orbit has the --size of the headless mode
                orbitSettings.height = opt.height;
                // Framed for --size as the headless mode frames it: the same frames either way.
                orbitSettings.view = resolveView(opt.homeRequest, space.up, space.boundsMin,
                                                 space.boundsMax, opt.width, opt.height);
                orbitSettings.view.azimuthDeg += 360.0 * orbitNext / opt.frames;
                orbitRequest = lastRequest = link.request(orbitSettings, opt.samples);
                requestDone = false;
            }
        } else if (st.motion &&
                   (requestDone || now - lastRequestTime > std::chrono::milliseconds(100))) {
            // Moving: in auto the frame budget picks a level and size that hold --fps; fixed
            // keeps the level at half resolution.
            FrameSettings c = s;
            if (budget && coarse.request != 0) // superseded unfinished: at least this slow
                budget->observe(
                    coarse.choice, coarse.fullPixels,
                    std::chrono::duration<double, std::milli>(now - coarse.sent).count());
            coarse.sent = now;
            coarse.fullPixels = double(s.width) * double(s.height);
            coarse.choice = budget && st.controls.autoLevel ? budget->moving(coarse.fullPixels)
                                                            : BudgetChoice{level, 0.5};
            budgetedSettings(c, coarse.choice);
            lastRequest = coarse.request = link.request(c);
            lastRequestTime = now;
            requestDone = false;
            coarseInFlight = true;
            st.motion = false;
        } else if (!st.motion &&
                   ((coarseInFlight && still) || st.needFull ||
                    (requestDone && (texW != s.width || texH != s.height) && !coarseInFlight))) {
            bool refine = coarseInFlight && still;
            // Still: the server adds sample passes until a camera change supersedes them.
            lastRequest = link.request(s, opt.samples);
            lastRequestTime = now;
            requestDone = false;
            coarseInFlight = false;
            st.needFull = false;
            if (refine) {
                refineRequest = lastRequest;
                motionStopped = st.lastMotion;
            }
        }

        while (!completions.empty() && now - completions.front() > std::chrono::seconds(1))
            completions.pop_front();
        HudFigures figures;
        figures.framesPerSecond = double(completions.size());
        figures.last = &link.lastCompleted();
        figures.levels = &link.levels();
        figures.liveClients = link.liveClients();
        figures.serverSilent = link.serverSilent();
        figures.moving = coarseInFlight || st.button >= 0;
        figures.framebufferWidth = fbw;
        figures.framebufferHeight = fbh;
        if (recorder.recording())
            figures.recording = recorder.path();
        const HudControls before = st.controls;
        bool hudChanged = hud->prepare(figures, st.controls);
        // Only a complete frame reaches the screen: the last one stays until the next is whole.
        const CompletedImage& image = link.completedImage();
        if (image.width > 0 && image.serial != shownSerial) {
            glBindTexture(GL_TEXTURE_2D, tex);
            if (image.width != texW || image.height != texH) {
                texW = image.width;
                texH = image.height;
                glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, texW, texH, 0, GL_RGB, GL_UNSIGNED_BYTE,
                             image.pixels.data());
            } else {
                glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, texW, texH, GL_RGB, GL_UNSIGNED_BYTE,
                                image.pixels.data());
            }
            shownSerial = image.serial;
            newImage = true;
        }
        // The window is drawn again only when what it shows changed (a new picture, the HUD, a
        // resize or an expose, a recording): a still window costs llvmpipe nothing, and the
        // clients on the same cores render faster.
        const bool redraw = newImage || fbw != drawnW || fbh != drawnH || st.refresh ||
                            hud->needsFrame() || recorder.recording() || st.toggleRecording ||
                            recordAtStart || now - lastDraw > std::chrono::milliseconds(500);
        if (redraw) {
            ++framesDrawn;
            newImage = false;
            st.refresh = false;
            drawnW = fbw, drawnH = fbh;
            lastDraw = now;
            glViewport(0, 0, fbw, fbh);
            glClearColor(41 / 255.f, 44 / 255.f, 52 / 255.f, 1.f);
            glClear(GL_COLOR_BUFFER_BIT);
            if (texW > 0) {
                glEnable(GL_TEXTURE_2D);
                glBindTexture(GL_TEXTURE_2D, tex);
                glMatrixMode(GL_PROJECTION);
                glLoadIdentity();
                glMatrixMode(GL_MODELVIEW);
                glLoadIdentity();
                glColor4f(1, 1, 1, 1);
                // Row 0 of the image is the top: flip t.
                glBegin(GL_QUADS);
                glTexCoord2f(0, 1), glVertex2f(-1, -1);
                glTexCoord2f(1, 1), glVertex2f(1, -1);
                glTexCoord2f(1, 0), glVertex2f(1, 1);
                glTexCoord2f(0, 0), glVertex2f(-1, 1);
                glEnd();
                glDisable(GL_TEXTURE_2D);
            }
            hudChanged = hud->drawOver(figures, st.controls) || hudChanged;
            if (hud->visible() && now - lastHudLog > std::chrono::seconds(5)) {
                lastHudLog = now;
                spdlog::info(
                    "HUD: {:.3f} ms per frame drawn (median {:.3f} ms; {:.3f} ms with its GL "
                    "work finished)",
                    hud->lastMs(), hud->medianMs(), hud->finishedMs());
            }

            // Recording: what the window shows, at a steady --record-fps (frames repeat while the
            // picture waits for the cluster, so the video plays in real time).
            if (recordAtStart && texW > 0) {
                recordAtStart = false;
                st.toggleRecording = false;
                try {
                    std::error_code ec;
                    if (!opt.outDir.empty())
                        std::filesystem::create_directories(opt.outDir,
                                                            ec); // --record may lie in it
                    recorder.start(opt.recordPath, fbw, fbh, opt.recordFps, "--record");
                    recordStart = now;
                    hud->message("recording to " + opt.recordPath + " (V stops)");
                } catch (const InputError& e) {
                    hud->message(e.what());
                }
            }
            if (st.toggleRecording) {
                st.toggleRecording = false;
                if (recorder.recording()) {
                    hud->message(recorder.stop());
                } else {
                    std::error_code ec;
                    std::filesystem::create_directories(outDir, ec); // as P does
                    const std::string path =
                        nextFreeName(outDir, "k10-recording-%03d.mp4", recordings);
                    try {
                        recorder.start(path, fbw, fbh, opt.recordFps, "V");
                        recordStart = now;
                        hud->message("recording to " + path + " (V stops)");
                    } catch (const InputError& e) {
                        hud->message(e.what()); // the window keeps running
                    }
                }
            }
            if (recorder.recording()) {
                if (fbw != recorder.width() || fbh != recorder.height()) {
                    hud->message("window resized: " + recorder.stop());
                } else {
                    const double elapsed = std::chrono::duration<double>(now - recordStart).count();
                    const uint64_t due = uint64_t(elapsed * opt.recordFps) + 1;
                    if (due > recorder.frames()) {
                        readWindow(fbw, fbh, readBack, rowScratch);
                        for (uint64_t k = recorder.frames(); k < due && recorder.recording(); ++k)
                            if (!recorder.add(readBack))
                                hud->message("recording stopped: ffmpeg is gone");
                    }
                }
            }
            glfwSwapBuffers(win);
        } // redraw
        if (hudChanged && (before.level != st.controls.level || before.mode != st.controls.mode ||
                           before.autoLevel != st.controls.autoLevel))
            st.needFull = true;

        if (st.screenshot && image.width > 0) {
            std::error_code ec;
            std::filesystem::create_directories(outDir, ec);
            const std::string path = nextFreeName(outDir, "k10-screenshot-%03d.png", screenshots);
            try {
                writePng(path, image.width, image.height, image.pixels);
                spdlog::info("saved {}", path);
                hud->message("screenshot saved to " + path);
            } catch (const std::exception& e) {
                hud->message(std::string("screenshot not saved: ") + e.what());
            }
        }
        st.screenshot = false;

        if (now - lastTitle > std::chrono::milliseconds(250)) {
            lastTitle = now;
            char title[256];
            std::string err = "IoU n/a | Hausdorff n/a";
            uint32_t prims = 0;
            if (level < double(link.levels().size())) {
                const LevelInfo& li = link.levels()[size_t(level)];
                prims = li.primitives;
                if (li.measured) {
                    char e[96];
                    std::snprintf(e, sizeof(e), "IoU %.3f | Hausdorff %.2f vox", li.iou,
                                  li.hausdorffVox);
                    err = e;
                }
            }
            const FrameResult& shown = link.lastCompleted();
            std::snprintf(title, sizeof(title),
                          "K10 | %d fps | level %g/%d | %u primitives | %u clients | %s | "
                          "samples %d/%d%s",
                          int(completions.size()), level, st.levelCount - 1, prims,
                          link.liveClients(), err.c_str(), shown.settings.samplePass + 1,
                          shown.samples, link.serverSilent() ? " | server not answering" : "");
            glfwSetWindowTitle(win, title);
        }
    }
    if (recorder.recording())
        spdlog::info("{}", recorder.stop());
    spdlog::info(
        "window: {} frames drawn in {} passes of its loop; the HUD ran ImGui {} times ({})",
        framesDrawn, passes, hud->imguiFrames(),
        hud->cached() ? "cached in a texture" : "drawn directly");
    link.sayBye();
    link.poll(0);
    glDeleteTextures(1, &tex);
    hud.reset();
    glfwDestroyWindow(win);
    glfwTerminate();
    return 0;
}

} // namespace k10
