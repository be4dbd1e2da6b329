// k10-bench-hud [--size WxH] [--seconds S] [--fps F] [--shots DIR]: what the display's HUD costs
// a frame, its GL work counted (glFinish before and after it, so Mesa llvmpipe's deferred
// rasterisation is the HUD's), on a window the size of the display's (needs an X display:
// tests/bench/bench_hud.sh runs it under Xvfb). The frames are paced at F a second with the
// picture drawn as the display draws it (one textured quad), and the HUD's figures change as
// they do while a cluster delivers frames (a new frame every other frame, the frame rate and
// tiles changing). Modes, interleaved in rounds so that the machine's load falls on all alike:
//   hidden: the HUD off (the cost of the measurement itself: two glFinish calls);
//   direct: ImGui runs and draws over the picture on every frame (the HUD before its cache);
//   cached: the HUD drawn into a texture when its figures change, composited each frame;
//   hover:  cached with the pointer moving over the panel (interaction re-renders every frame).
// Prints per mode the median, 95th and 99th percentile and maximum milliseconds per frame, how
// many frames ran ImGui, and the median of the frames that did and of those that did not.
#include <GLFW/glfw3.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "../../display_driver/src/hud/hud.hpp"
#include "k10/util/image_io.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double ms(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
}

// CPU time of the whole process (the main thread and llvmpipe's rasteriser threads): what the
// HUD costs when the machine is shared and wall time mostly measures waiting for a core.
double processCpuMs() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

double quantile(std::vector<double> v, double q) {
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

struct Mode {
    const char* name = "";
    bool shown = true, cached = true, hover = false;
    std::vector<double> hudMs = {}, imguiMs = {}, compositeMs = {};
    std::vector<double> cpuMs = {}, cpuImguiMs = {}, cpuCompositeMs = {};
    uint64_t frames = 0, imguiFrames = 0;
};

} // namespace

int main(int argc, char** argv) {
    CLI::App app("HUD cost per frame, GL work counted");
    std::string size = "1920x1080", shots;
    double seconds = 6, fps = 60;
    app.add_option("--size", size, "window size WxH");
    app.add_option("--seconds", seconds, "seconds per mode (split in rounds)");
    app.add_option("--fps", fps, "frames per second the loop is paced at");
    app.add_option("--shots", shots, "write direct.png and cached.png of one frame here");
    CLI11_PARSE(app, argc, argv);
    int width = 0, height = 0;
    if (std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2 || width < 64 || height < 64) {
        std::fprintf(stderr, "--size %s: expected WxH of at least 64x64\n", size.c_str());
        return 2;
    }
    if (!glfwInit()) {
        std::fprintf(stderr, "no display (run under Xvfb: tests/bench/bench_hud.sh)\n");
        return 2;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 1);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    GLFWwindow* win = glfwCreateWindow(width, height, "K10 HUD bench", nullptr, nullptr);
    if (!win) {
        std::fprintf(stderr, "no GL window\n");
        return 2;
    }
    glfwMakeContextCurrent(win);
    glfwSwapInterval(0);
    std::printf("GL: %s, %s; window %dx%d, paced at %g frames/s\n",
                reinterpret_cast<const char*>(glGetString(GL_RENDERER)),
                reinterpret_cast<const char*>(glGetString(GL_VERSION)), width, height, fps);

    // The picture: noise, so that blending has real pixels under it.
    std::vector<uint8_t> pixels(size_t(width) * size_t(height) * 3);
    std::mt19937 rng(7);
    for (auto& p : pixels)
        p = uint8_t(rng() >> 24);
    GLuint tex = 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, width, height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                 pixels.data());
    auto drawPicture = [&] {
        int fbw = 0, fbh = 0;
        glfwGetFramebufferSize(win, &fbw, &fbh);
        glViewport(0, 0, fbw, fbh);
        glClear(GL_COLOR_BUFFER_BIT);
        glEnable(GL_TEXTURE_2D);
        glBindTexture(GL_TEXTURE_2D, tex);
        glMatrixMode(GL_PROJECTION);
        glLoadIdentity();
        glMatrixMode(GL_MODELVIEW);
        glLoadIdentity();
        glColor4f(1, 1, 1, 1);
        glBegin(GL_QUADS);
        glTexCoord2f(0, 1), glVertex2f(-1, -1);
        glTexCoord2f(1, 1), glVertex2f(1, -1);
        glTexCoord2f(1, 0), glVertex2f(1, 1);
        glTexCoord2f(0, 0), glVertex2f(-1, 1);
        glEnd();
        glDisable(GL_TEXTURE_2D);
    };

    k10::Hud hud(win);
    hud.toggle(); // the HUD shown
    std::vector<k10::LevelInfo> levels;
    for (int l = 0; l < 12; ++l)
        levels.push_back(
            {uint32_t(5871 >> (l / 2)), 1.0 - 0.004 * l * l, 0.3 * l, 0.002 * l, true});
    k10::FrameResult last;
    last.clientTiles = {{"node-a:1", 140}, {"node-b:1", 132}};
    k10::HudFigures figures;
    figures.last = &last;
    figures.levels = &levels;
    figures.liveClients = 2;
    glfwGetFramebufferSize(win, &figures.framebufferWidth, &figures.framebufferHeight);
    k10::HudControls controls;
    controls.level = 0;

    uint64_t frame = 0;
    auto step = [&](bool hover) {
        // The figures of a cluster delivering every other frame.
        if (frame % 2 == 0) {
            ++last.requestId;
            last.tiles = 272 + uint32_t(frame % 7);
            last.displayMs = 25 + double(frame % 13);
            last.displayFirstTileMs = 3 + double(frame % 5);
            last.clientTiles[0].second = 130 + uint32_t(frame % 11);
        }
        figures.framesPerSecond = 28 + double((frame / 20) % 5);
        figures.moving = (frame / 90) % 2 == 0;
        // (As the window's cursor callback does, the pointer is told to the HUD.)
        if (hover) // over the panel's figures (top left), moving a little each frame
            glfwSetCursorPos(win, 60 + double(frame % 40), 30 + double(frame % 7));
        else
            glfwSetCursorPos(win, width - 40, height - 40);
        double px = 0, py = 0;
        glfwGetCursorPos(win, &px, &py);
        hud.pointerAt(px, py);
        glfwPollEvents();
        ++frame;
    };

    std::vector<Mode> modes(4);
    modes[0] = {.name = "hidden", .shown = false, .cached = true, .hover = false};
    modes[1] = {.name = "direct", .shown = true, .cached = false, .hover = false};
    modes[2] = {.name = "cached", .shown = true, .cached = true, .hover = false};
    modes[3] = {.name = "hover", .shown = true, .cached = true, .hover = true};
    auto use = [&](const Mode& m) {
        hud.setCached(m.cached);
        if (hud.visible() != m.shown)
            hud.toggle();
    };
    const auto period = std::chrono::duration<double>(1.0 / fps);
    const int rounds = 6;
    const int perRound = std::max(10, int(seconds * fps / rounds));
    // Warm up: the font atlas, the framebuffer, llvmpipe's shaders.
    for (Mode& m : modes) {
        use(m);
        for (int i = 0; i < 20; ++i) {
            step(m.hover);
            drawPicture();
            hud.draw(figures, controls);
            glfwSwapBuffers(win);
        }
    }
    auto next = Clock::now();
    for (int r = 0; r < rounds; ++r) {
        for (Mode& m : modes) {
            use(m);
            for (int i = 0; i < perRound; ++i) {
                std::this_thread::sleep_until(next);
                next = std::max(Clock::now(),
                                next + std::chrono::duration_cast<Clock::duration>(period));
                step(m.hover);
                drawPicture();
                glFinish(); // the picture's GL work is not the HUD's
                const uint64_t before = hud.imguiFrames();
                const double c0 = processCpuMs();
                const auto t0 = Clock::now();
                hud.draw(figures, controls);
                glFinish(); // the HUD's deferred rasterisation counted
                const auto t1 = Clock::now();
                const double cpu = processCpuMs() - c0;
                // The first frames after a switch re-render the cache and let ImGui settle.
                if (i >= 3) {
                    const bool ran = hud.imguiFrames() != before;
                    m.hudMs.push_back(ms(t0, t1));
                    (ran ? m.imguiMs : m.compositeMs).push_back(ms(t0, t1));
                    m.cpuMs.push_back(cpu);
                    (ran ? m.cpuImguiMs : m.cpuCompositeMs).push_back(cpu);
                    m.imguiFrames += ran;
                    ++m.frames;
                }
                glfwSwapBuffers(win);
            }
        }
    }
    std::printf("HUD ms per frame, GL work finished\n%-7s %9s %9s %9s %9s   %-22s %s\n", "mode",
                "median", "p95", "p99", "max", "frames running ImGui", "median: ImGui / not");
    for (const Mode& m : modes)
        std::printf("%-7s %6.3f ms %6.3f ms %6.3f ms %6.3f ms   %4llu of %-12llu %.3f / %.3f ms\n",
                    m.name, quantile(m.hudMs, 0.5), quantile(m.hudMs, 0.95),
                    quantile(m.hudMs, 0.99), quantile(m.hudMs, 1.0),
                    static_cast<unsigned long long>(m.imguiFrames),
                    static_cast<unsigned long long>(m.frames), quantile(m.imguiMs, 0.5),
                    quantile(m.compositeMs, 0.5));
    std::printf("median ratio direct / cached: %.1f\n",
                quantile(modes[1].hudMs, 0.5) / std::max(1e-6, quantile(modes[2].hudMs, 0.5)));
    std::printf("HUD CPU ms per frame, all threads of the process (robust to a shared machine)\n");
    for (const Mode& m : modes)
        std::printf("%-7s %6.3f ms %6.3f ms %6.3f ms %6.3f ms   %-22s %.3f / %.3f ms\n", m.name,
                    quantile(m.cpuMs, 0.5), quantile(m.cpuMs, 0.95), quantile(m.cpuMs, 0.99),
                    quantile(m.cpuMs, 1.0), "", quantile(m.cpuImguiMs, 0.5),
                    quantile(m.cpuCompositeMs, 0.5));
    std::printf("median CPU ratio direct / cached: %.1f\n",
                quantile(modes[1].cpuMs, 0.5) / std::max(1e-6, quantile(modes[2].cpuMs, 0.5)));

    if (!shots.empty()) {
        // One frame both ways with the same figures (the HUD's own "HUD ms" line differs).
        glfwSetCursorPos(win, width - 40, height - 40);
        glfwPollEvents();
        std::vector<uint8_t> shot(size_t(width) * size_t(height) * 3);
        for (const Mode& m : {modes[1], modes[2]}) {
            use(m);
            for (int i = 0; i < 3; ++i) {
                drawPicture();
                hud.draw(figures, controls);
            }
            glPixelStorei(GL_PACK_ALIGNMENT, 1);
            glReadBuffer(GL_BACK);
            glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, shot.data());
            std::vector<uint8_t> flipped(shot.size());
            const size_t row = size_t(width) * 3;
            for (int y = 0; y < height; ++y)
                std::copy_n(shot.data() + size_t(height - 1 - y) * row, row,
                            flipped.data() + size_t(y) * row);
            k10::writePng(shots + "/" + m.name + ".png", width, height, flipped);
            glfwSwapBuffers(win);
        }
    }
    glfwDestroyWindow(win);
    glfwTerminate();
    return 0;
}
