#pragma once
// The display's on-screen layer, drawn with Dear ImGui (Debian libimgui-dev, its GLFW and
// OpenGL 2 backends built from the package's sources) over the rendered picture:
//  - the HUD (Tab): frame rate and times, the level slider and the auto/fixed choice, the mode,
//    the level's primitives, IoU and Hausdorff, live clients and the tiles each rendered (a bar
//    per client), dropped and re-queued tiles, the error-versus-level curve with the level marked;
//  - the help (H) and short messages ("screenshot saved to ...", recordings), also printed on
//    the terminal.
// When none of them is showing, ImGui is not run at all (no cost per frame). When one is, it is
// cached: ImGui runs and draws into a texture (OverlayTexture) only when what it shows changes -
// input over the HUD, a toggle, a message or a control at once, the figures at most
// 1 / kFigureInterval times a second - and each frame composites that texture as one quad.
#include <array>
#include <chrono>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "overlay_texture.hpp"

#include "k10/display/display_link.hpp"

struct GLFWwindow;

namespace k10 {

// What the HUD shows.
struct HudFigures {
    double framesPerSecond = 0;
    const FrameResult* last = nullptr; // the latest complete frame
    const std::vector<LevelInfo>* levels = nullptr;
    uint32_t liveClients = 0;
    bool serverSilent = false;
    bool moving = false;
    std::string recording;                           // the file being recorded, empty when not
    int framebufferWidth = 0, framebufferHeight = 0; // the window's (0: the HUD asks GLFW)
};

// What the HUD lets the user change.
struct HudControls {
    float level = 0;       // continuous slider; the display rounds it while levels are integers
    bool autoLevel = true; // auto: a coarser level while the camera moves; fixed: always `level`
    int mode = 0;          // RenderMode
};

class Hud {
  public:
    // Installs ImGui on the window after the display's own callbacks (ImGui chains to them).
    explicit Hud(GLFWwindow* window);
    ~Hud();
    Hud(const Hud&) = delete;
    Hud& operator=(const Hud&) = delete;

    void toggle() { visible_ = !visible_; }
    bool visible() const { return visible_; }
    void toggleHelp() { help_ = !help_; }
    // Shown on screen for a few seconds and printed on the terminal.
    void message(const std::string& text);
    // The pointer moved (the window's cursor callback; without it the HUD asks GLFW each pass,
    // an X round trip).
    void pointerAt(double x, double y) { pointerX_ = x, pointerY_ = y, pointerKnown_ = true; }
    // The pointer or keyboard is over a HUD window: the trackball must not see the event.
    bool wantsMouse() const;
    bool wantsKeyboard() const;
    // Each pass of the display's loop: brings the cached HUD up to date (ImGui runs when what it
    // shows changed). True when a control changed.
    bool prepare(const HudFigures& figures, HudControls& controls);
    // Whether the window must be drawn again for the HUD (its picture changed, it appeared or
    // went, or it is drawn directly).
    bool needsFrame() const;
    // Draws the HUD over the current GL frame (call after the picture, before swapping). True
    // when a control changed (drawn directly).
    bool drawOver(const HudFigures& figures, HudControls& controls);
    // prepare() then drawOver(): a window drawn on every pass.
    bool draw(const HudFigures& figures, HudControls& controls);
    // Time the HUD spent on the last frame drawn (drawOver and the prepare calls since the
    // frame before) and the median of the last 240 frames, milliseconds (a
    // median: on a shared machine a draw preempted by another process says nothing of the HUD).
    // Every 30th draw is timed to completion of its GL work (glFinish before and after, so
    // llvmpipe's deferred rasterisation is counted too): finishedMs is the median of those.
    double lastMs() const { return lastMs_; }
    double medianMs() const { return median(recent_); }
    double finishedMs() const { return median(finished_); }
    // Cached (the default; direct when the GL has no framebuffer objects) or direct: ImGui runs
    // and draws over the picture on every frame (the way before the cache; the benchmark
    // compares both).
    void setCached(bool cached);
    bool cached() const { return overlay_ && overlay_->available() && cached_; }
    // ImGui frames run so far (cached: re-renders of the texture).
    uint64_t imguiFrames() const { return imguiFrames_; }
    // The figures re-render the cached HUD at most this often (interaction at once).
    static constexpr std::chrono::milliseconds kFigureInterval{250};

  private:
    using Clock = std::chrono::steady_clock;
    struct Message {
        std::string text;
        Clock::time_point until;
    };
    bool drawPanel(const HudFigures& figures, HudControls& controls);
    // One ImGui frame drawn to the current framebuffer; into the cache: premultiplied, and the
    // rectangle it covers kept. True when a control changed.
    bool runImGui(const HudFigures& figures, HudControls& controls, bool intoCache);
    // Whether the cached HUD must be drawn again this frame.
    bool needsRender(const HudFigures& figures, const HudControls& controls, Clock::time_point now);

    GLFWwindow* window_;
    bool visible_ = false, help_ = false;
    std::deque<Message> messages_;
    uint64_t messageSerial_ = 0; // counts message() calls and expiries

    // The cache and what it was drawn from.
    std::unique_ptr<OverlayTexture> overlay_;
    bool cached_ = true;
    bool cacheValid_ = false;
    PixelRect cacheRect_; // framebuffer pixels the cached HUD covers
    float rectX0_ = 0, rectY0_ = 0, rectX1_ = 0, rectY1_ = 0; // the same, window coordinates
    int fbWidth_ = 0, fbHeight_ = 0;
    bool renderedVisible_ = false, renderedHelp_ = false;
    uint64_t renderedSerial_ = 0;
    HudControls renderedControls_;
    uint64_t figuresKey_ = 0;
    Clock::time_point renderedAt_{};
    double cursorX_ = -1, cursorY_ = -1; // where the pointer was at the last pass
    double pointerX_ = -1, pointerY_ = -1;
    bool pointerKnown_ = false;
    int buttons_ = 0;
    std::array<bool, 512> keys_{};
    int settle_ = 0; // frames still drawn after an interaction (ImGui settles a frame late)
    uint64_t imguiFrames_ = 0;
    bool showing_ = false, composited_ = false, pictureChanged_ = false;
    double prepareMs_ = 0;

    static double median(std::vector<double> v);
    double lastMs_ = 0;
    uint64_t draws_ = 0;
    std::vector<double> recent_, finished_; // rings of the last draw times
    std::vector<float> curve_;              // scratch for the error curve
};

extern const char* const kDisplayHelp;

} // namespace k10
