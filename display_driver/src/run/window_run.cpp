// The interactive display: a GLFW window whose texture receives the tiles as they stream in,
// painted as one textured quad with legacy OpenGL (which Mesa's llvmpipe supports), and driven
// by the virtual trackball.
#include <GLFW/glfw3.h>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <optional>
#include <spdlog/spdlog.h>

#include "k10/display/display_link.hpp"
#include "k10/display/display_options.hpp"
#include "k10/display/level_budget.hpp"
#include "k10/display/trackball.hpp"
#include "k10/util/image_io.hpp"
#include "k10/util/input_error.hpp"

namespace k10 {

namespace {

using Clock = std::chrono::steady_clock;

const char* kHelp = "K10 display\n"
                    "  left drag        rotate (arcball)\n"
                    "  right/middle drag pan\n"
                    "  wheel            zoom\n"
                    "  [ ] or - +       coarser / finer level of detail\n"
                    "  R reset view, P screenshot, H help, Q/Esc quit\n";

struct WindowState {
    Trackball trackball;
    int button = -1; // GLFW mouse button held, -1 none
    double lastX = 0, lastY = 0;
    bool motion = false;  // the camera changed since the last request
    bool needFull = true; // a full-quality frame is due (level change, reset, start)
    Clock::time_point lastMotion = Clock::now();
    double level = 0; // the user's level t (refinement target)
    int levelCount = 1;
    bool screenshot = false;
};

WindowState* stateOf(GLFWwindow* w) {
    return static_cast<WindowState*>(glfwGetWindowUserPointer(w));
}

void onMouseButton(GLFWwindow* w, int button, int action, int) {
    WindowState& s = *stateOf(w);
    if (action == GLFW_PRESS) {
        s.button = button;
        glfwGetCursorPos(w, &s.lastX, &s.lastY);
    } else if (button == s.button) {
        s.button = -1;
    }
}

void onCursor(GLFWwindow* w, double x, double y) {
    WindowState& s = *stateOf(w);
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
    s.trackball.zoom(dy);
    s.motion = true;
    s.lastMotion = Clock::now();
}

void onKey(GLFWwindow* w, int key, int, int action, int) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT)
        return;
    WindowState& s = *stateOf(w);
    switch (key) {
    case GLFW_KEY_Q:
    case GLFW_KEY_ESCAPE:
        glfwSetWindowShouldClose(w, 1);
        break;
    case GLFW_KEY_R:
        s.trackball.reset();
        s.needFull = true;
        break;
    case GLFW_KEY_LEFT_BRACKET:
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT:
        // Higher level numbers are coarser (fewer primitives).
        if (s.level + 1 < s.levelCount)
            ++s.level, s.needFull = true;
        break;
    case GLFW_KEY_RIGHT_BRACKET:
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD:
        if (s.level > 0)
            --s.level, s.needFull = true;
        break;
    case GLFW_KEY_P:
        s.screenshot = true;
        break;
    case GLFW_KEY_H:
        std::fputs(kHelp, stdout), std::fflush(stdout);
        break;
    default:
        break;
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
    WindowState st{Trackball(opt.home)};
    st.level = opt.level;
    glfwSetWindowUserPointer(win, &st);
    glfwSetMouseButtonCallback(win, onMouseButton);
    glfwSetCursorPosCallback(win, onCursor);
    glfwSetScrollCallback(win, onScroll);
    glfwSetKeyCallback(win, onKey);
    std::fputs(kHelp, stdout);

    DisplayLink link(opt.server, opt.encodings);
    GLuint tex = 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    int texW = 0, texH = 0;
    uint64_t uploadedTiles = ~0ull, uploadedRequest = 0;

    bool coarseInFlight = false, requestDone = true;
    std::optional<LevelBudget> budget;
    CoarseFrame coarse;
    uint64_t refineRequest = 0; // the full-quality frame that follows a motion
    Clock::time_point motionStopped;
    uint64_t lastRequest = 0;
    Clock::time_point lastRequestTime = Clock::now(), lastTitle = Clock::now();
    std::deque<Clock::time_point> completions;
    int screenshots = 0;
    const auto stillAfter = std::chrono::duration<double>(opt.refineDelayS * 0.25);

    while (!glfwWindowShouldClose(win)) {
        glfwPollEvents();
        if (link.poll(st.button >= 0 ? 1 : 4)) {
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
            st.level = std::min(st.level, double(st.levelCount - 1));
        }
        observeBudget(budget, link, st.level, opt.fps, coarse);
        if (auto r = link.takeRejection())
            spdlog::warn("frame refused: {}", *r);

        int fbw, fbh;
        glfwGetFramebufferSize(win, &fbw, &fbh);
        auto now = Clock::now();
        FrameSettings s;
        s.width = std::max(fbw, 1);
        s.height = std::max(fbh, 1);
        s.level = st.level;
        s.mode = opt.mode;
        s.view = st.trackball.view();
        bool still = now - st.lastMotion > stillAfter;
        if (st.motion && (requestDone || now - lastRequestTime > std::chrono::milliseconds(100))) {
            // Moving: the frame budget picks a level and size that hold --fps.
            FrameSettings c = s;
            if (budget && coarse.request != 0) // superseded unfinished: at least this slow
                budget->observe(
                    coarse.choice, coarse.fullPixels,
                    std::chrono::duration<double, std::milli>(now - coarse.sent).count());
            coarse.sent = now;
            coarse.fullPixels = double(s.width) * double(s.height);
            coarse.choice =
                budget ? budget->moving(coarse.fullPixels) : BudgetChoice{st.level, 0.5};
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
            lastRequest = link.request(s);
            lastRequestTime = now;
            requestDone = false;
            coarseInFlight = false;
            st.needFull = false;
            if (refine) {
                refineRequest = lastRequest;
                motionStopped = st.lastMotion;
            }
        }

        FrameCanvas& canvas = link.canvas();
        if (canvas.width() > 0 &&
            (canvas.received() != uploadedTiles || link.currentRequest() != uploadedRequest)) {
            glBindTexture(GL_TEXTURE_2D, tex);
            if (canvas.width() != texW || canvas.height() != texH) {
                texW = canvas.width();
                texH = canvas.height();
                glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, texW, texH, 0, GL_RGB, GL_UNSIGNED_BYTE,
                             canvas.pixels().data());
            } else {
                glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, texW, texH, GL_RGB, GL_UNSIGNED_BYTE,
                                canvas.pixels().data());
            }
            uploadedTiles = canvas.received();
            uploadedRequest = link.currentRequest();
        }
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
            // Row 0 of the image is the top: flip t.
            glBegin(GL_QUADS);
            glTexCoord2f(0, 1), glVertex2f(-1, -1);
            glTexCoord2f(1, 1), glVertex2f(1, -1);
            glTexCoord2f(1, 0), glVertex2f(1, 1);
            glTexCoord2f(0, 0), glVertex2f(-1, 1);
            glEnd();
            glDisable(GL_TEXTURE_2D);
        }
        glfwSwapBuffers(win);

        if (st.screenshot && canvas.width() > 0) {
            std::filesystem::path dir = opt.outDir.empty() ? "." : opt.outDir;
            std::filesystem::create_directories(dir);
            char name[48];
            std::snprintf(name, sizeof(name), "k10-screenshot-%03d.png", screenshots++);
            writePng((dir / name).string(), canvas.width(), canvas.height(), canvas.pixels());
            spdlog::info("saved {}", (dir / name).string());
        }
        st.screenshot = false;

        while (!completions.empty() && now - completions.front() > std::chrono::seconds(1))
            completions.pop_front();
        if (now - lastTitle > std::chrono::milliseconds(250)) {
            lastTitle = now;
            char title[256];
            std::string err = "IoU n/a | Hausdorff n/a";
            uint32_t prims = 0;
            if (st.level < double(link.levels().size())) {
                const LevelInfo& li = link.levels()[size_t(st.level)];
                prims = li.primitives;
                if (li.measured) {
                    char e[96];
                    std::snprintf(e, sizeof(e), "IoU %.3f | Hausdorff %.2f vox", li.iou,
                                  li.hausdorffVox);
                    err = e;
                }
            }
            std::snprintf(title, sizeof(title),
                          "K10 | %d fps | level %g/%d | %u primitives | %u clients | %s%s",
                          int(completions.size()), st.level, st.levelCount - 1, prims,
                          link.liveClients(), err.c_str(),
                          link.serverSilent() ? " | server not answering" : "");
            glfwSetWindowTitle(win, title);
        }
    }
    link.sayBye();
    link.poll(0);
    glDeleteTextures(1, &tex);
    glfwDestroyWindow(win);
    glfwTerminate();
    return 0;
}

} // namespace k10
