#include "hud.hpp"

#include <GLFW/glfw3.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl2.h>

namespace k10 {

const char* const kDisplayHelp = "K10 display\n"
                                 "  left drag         rotate (arcball)\n"
                                 "  right/middle drag pan\n"
                                 "  wheel             zoom\n"
                                 "  [ ] or - +        coarser / finer level of detail\n"
                                 "  F fit the object, R reset the view\n"
                                 "  Tab HUD, P screenshot, V start/stop a recording\n"
                                 "  H help, Q/Esc quit\n";

namespace {
constexpr auto kMessageLife = std::chrono::seconds(4);
}

Hud::Hud(GLFWwindow* window) : window_(window) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr; // no imgui.ini written beside the user's files
    io.LogFilename = nullptr;
    ImGui::StyleColorsDark();
    ImGui::GetStyle().Alpha = 0.92f;
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL2_Init();
    overlay_ = std::make_unique<OverlayTexture>();
}

Hud::~Hud() {
    ImGui_ImplOpenGL2_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
}

double Hud::median(std::vector<double> v) {
    if (v.empty())
        return 0;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}

void Hud::message(const std::string& text) {
    std::fprintf(stdout, "%s\n", text.c_str());
    std::fflush(stdout);
    messages_.push_back({text, Clock::now() + kMessageLife});
    ++messageSerial_;
    while (messages_.size() > 4)
        messages_.pop_front();
}

bool Hud::wantsMouse() const {
    return (visible_ || help_) && ImGui::GetIO().WantCaptureMouse;
}

bool Hud::wantsKeyboard() const {
    return visible_ && ImGui::GetIO().WantTextInput;
}

void Hud::setCached(bool cached) {
    cached_ = cached;
    cacheValid_ = false;
}

namespace {

// The figures the HUD shows, hashed (FNV-1a over their bytes): a change re-renders the cache.
struct FigureHash {
    uint64_t h = 1469598103934665603ull;
    template <class T> void add(const T& v) {
        unsigned char bytes[sizeof(T)];
        std::memcpy(bytes, &v, sizeof(T));
        for (unsigned char b : bytes)
            h = (h ^ b) * 1099511628211ull;
    }
    void add(const std::string& s) {
        for (char c : s)
            add(c);
        add(s.size());
    }
};

uint64_t figuresKey(const HudFigures& f) {
    FigureHash k;
    k.add(f.framesPerSecond);
    k.add(f.liveClients);
    k.add(f.serverSilent);
    k.add(f.moving);
    k.add(f.recording);
    k.add(f.levels ? f.levels->size() : 0);
    if (f.last) {
        k.add(f.last->requestId);
        k.add(f.last->tiles);
        k.add(f.last->requeued);
        k.add(f.last->droppedTotal);
        k.add(f.last->clientTiles.size());
    }
    return k.h;
}

bool sameControls(const HudControls& a, const HudControls& b) {
    return a.level == b.level && a.autoLevel == b.autoLevel && a.mode == b.mode;
}

// Run by the OpenGL backend before the HUD's first triangle (it sets its own blend first).
void premultipliedCallback(const ImDrawList*, const ImDrawCmd*) {
    OverlayTexture::premultipliedBlend();
}

} // namespace

bool Hud::needsRender(const HudFigures& f, const HudControls& controls, Clock::time_point now) {
    ImGuiIO& io = ImGui::GetIO();
    int fbw = f.framebufferWidth, fbh = f.framebufferHeight;
    if (fbw <= 0 || fbh <= 0)
        glfwGetFramebufferSize(window_, &fbw, &fbh);
    double x = pointerX_, y = pointerY_;
    if (!pointerKnown_)
        glfwGetCursorPos(window_, &x, &y);
    int buttons = 0;
    for (int b = 0; b < 3; ++b)
        buttons |= glfwGetMouseButton(window_, b) == GLFW_PRESS ? 1 << b : 0;
    auto over = [&](double px, double py) {
        constexpr float margin = 4; // borders, resize grips
        return px >= rectX0_ - margin && px < rectX1_ + margin && py >= rectY0_ - margin &&
               py < rectY1_ + margin;
    };
    const bool moved = x != cursorX_ || y != cursorY_;
    const bool wasOver = over(cursorX_, cursorY_), isOver = over(x, y);
    const bool keys = std::memcmp(keys_.data(), io.KeysDown, sizeof io.KeysDown) != 0 ||
                      !io.InputQueueCharacters.empty();
    const bool wheel = io.MouseWheel != 0 || io.MouseWheelH != 0;
    // At once: what the user did or toggled, and anything that changes the HUD's layout.
    bool atOnce = !cacheValid_ || fbw != fbWidth_ || fbh != fbHeight_ ||
                  visible_ != renderedVisible_ || help_ != renderedHelp_ ||
                  messageSerial_ != renderedSerial_ || !sameControls(controls, renderedControls_) ||
                  buttons != buttons_ || keys || (moved && (wasOver || isOver)) ||
                  (wheel && isOver) || ImGui::IsAnyItemActive();
    if (wheel && !isOver)
        io.MouseWheel = io.MouseWheelH = 0; // the trackball's zoom, not the HUD's
    cursorX_ = x, cursorY_ = y;
    buttons_ = buttons;
    fbWidth_ = fbw, fbHeight_ = fbh;
    if (atOnce) {
        settle_ = 2; // hover, focus and auto-sized windows settle a frame or two later
        return true;
    }
    if (settle_ > 0) {
        --settle_;
        return true;
    }
    // The figures: at most every kFigureInterval.
    return figuresKey(f) != figuresKey_ && now - renderedAt_ >= kFigureInterval;
}

bool Hud::prepare(const HudFigures& f, HudControls& controls) {
    const auto now = Clock::now();
    while (!messages_.empty() && messages_.front().until < now) {
        messages_.pop_front();
        ++messageSerial_;
    }
    showing_ = visible_ || help_ || !messages_.empty();
    if (!showing_) {
        cacheValid_ = false;
        return false; // nothing on screen: ImGui does not run
    }
    if (!cached())
        return false; // ImGui runs in drawOver
    auto t0 = Clock::now();
    bool changed = false;
    const bool render = needsRender(f, controls, now);
    // Every 30th frame drawn, a re-render is timed with its GL work finished.
    const bool finish = render && draws_ % 30 == 15;
    if (finish) {
        prepareMs_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        glFinish(); // the last frame's GL work is not the HUD's
        t0 = Clock::now();
    }
    if (render) {
        overlay_->begin(fbWidth_, fbHeight_, cacheRect_);
        changed = runImGui(f, controls, true);
        overlay_->end();
        // (Had the framebuffer failed, that frame went to the window: direct from now on.)
        cacheValid_ = overlay_->available();
        renderedVisible_ = visible_;
        renderedHelp_ = help_;
        renderedSerial_ = messageSerial_;
        renderedControls_ = controls;
        figuresKey_ = figuresKey(f);
        renderedAt_ = now;
        std::memcpy(keys_.data(), ImGui::GetIO().KeysDown, sizeof(bool) * keys_.size());
        pictureChanged_ = true;
    }
    if (finish)
        glFinish();
    prepareMs_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return changed;
}

bool Hud::needsFrame() const {
    return pictureChanged_ || showing_ != composited_ || (showing_ && !cached());
}

bool Hud::drawOver(const HudFigures& f, HudControls& controls) {
    composited_ = showing_;
    pictureChanged_ = false;
    if (!showing_)
        return false;
    const bool finish = draws_ % 30 == 15;
    if (finish)
        glFinish(); // the picture's own GL work is not the HUD's
    const auto t0 = Clock::now();
    bool changed = false;
    if (!cached())
        changed = runImGui(f, controls, false);
    else if (cacheValid_)
        overlay_->composite(cacheRect_);
    if (finish)
        glFinish();
    lastMs_ = prepareMs_ + std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    prepareMs_ = 0;
    if (draws_ > 0) { // the first builds the font atlas, once
        auto keep = [&](std::vector<double>& ring, uint64_t at) {
            if (ring.size() < 240)
                ring.push_back(lastMs_);
            else
                ring[size_t(at % 240)] = lastMs_;
        };
        keep(recent_, draws_);
        if (finish)
            keep(finished_, draws_ / 30);
    }
    ++draws_;
    return changed;
}

bool Hud::draw(const HudFigures& f, HudControls& controls) {
    const bool changed = prepare(f, controls);
    return drawOver(f, controls) || changed;
}

bool Hud::runImGui(const HudFigures& f, HudControls& controls, bool intoCache) {
    ++imguiFrames_;
    ImGui_ImplOpenGL2_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    if (intoCache)
        ImGui::GetBackgroundDrawList()->AddCallback(premultipliedCallback, nullptr);
    bool changed = false;
    const ImVec2 screen = ImGui::GetIO().DisplaySize;
    if (visible_)
        changed = drawPanel(f, controls);
    if (help_) {
        ImGui::SetNextWindowPos(ImVec2(screen.x * 0.5f, screen.y * 0.5f), ImGuiCond_Always,
                                ImVec2(0.5f, 0.5f));
        ImGui::Begin("Help", &help_,
                     ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse |
                         ImGuiWindowFlags_NoSavedSettings);
        ImGui::TextUnformatted(kDisplayHelp);
        ImGui::End();
    }
    if (!messages_.empty()) {
        ImGui::SetNextWindowPos(ImVec2(screen.x * 0.5f, screen.y - 10.f), ImGuiCond_Always,
                                ImVec2(0.5f, 1.0f));
        ImGui::SetNextWindowBgAlpha(0.75f);
        ImGui::Begin("##messages", nullptr,
                     ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                         ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_NoSavedSettings |
                         ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
        for (const Message& m : messages_)
            ImGui::TextUnformatted(m.text.c_str());
        ImGui::End();
    }
    ImGui::Render();
    ImDrawData* data = ImGui::GetDrawData();
    if (intoCache) {
        // The rectangle the HUD covers: the bounds of its vertices (its clip rectangles are
        // the whole screen for a window's frame).
        float x0 = screen.x, y0 = screen.y, x1 = 0, y1 = 0;
        for (int l = 0; l < data->CmdListsCount; ++l)
            for (const ImDrawVert& v : data->CmdLists[l]->VtxBuffer) {
                x0 = std::min(x0, v.pos.x), y0 = std::min(y0, v.pos.y);
                x1 = std::max(x1, v.pos.x), y1 = std::max(y1, v.pos.y);
            }
        x0 = std::max(x0, 0.f), y0 = std::max(y0, 0.f);
        x1 = std::min(x1, screen.x), y1 = std::min(y1, screen.y);
        rectX0_ = x0, rectY0_ = y0, rectX1_ = x1, rectY1_ = y1;
        const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
        cacheRect_ = {int(std::floor(x0 * scale.x)), int(std::floor(y0 * scale.y)),
                      int(std::ceil(x1 * scale.x)), int(std::ceil(y1 * scale.y))};
        cacheRect_.x0 = std::max(cacheRect_.x0, 0), cacheRect_.y0 = std::max(cacheRect_.y0, 0);
        cacheRect_.x1 = std::min(cacheRect_.x1, fbWidth_);
        cacheRect_.y1 = std::min(cacheRect_.y1, fbHeight_);
    }
    ImGui_ImplOpenGL2_RenderDrawData(data);
    return changed;
}

bool Hud::drawPanel(const HudFigures& f, HudControls& c) {
    bool changed = false;
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(290, 0), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.8f);
    ImGui::Begin("K10", nullptr, ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoCollapse);
    const FrameResult* last = f.last;
    ImGui::Text("%.1f frames/s  %.1f ms/frame", f.framesPerSecond, last ? last->displayMs : 0.0);
    ImGui::Text("first tile %.1f ms  (server %.1f ms)", last ? last->displayFirstTileMs : 0.0,
                last ? last->firstTileMs : 0.0);
    if (f.serverSilent)
        ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "server not answering");
    ImGui::Separator();

    const int levelCount = f.levels ? int(f.levels->size()) : 1;
    if (levelCount > 1) {
        ImGui::SetNextItemWidth(170);
        if (ImGui::SliderFloat("level", &c.level, 0.0f, float(levelCount - 1), "%.2f"))
            changed = true;
    } else {
        ImGui::TextUnformatted("level 0 (one level)");
    }
    if (ImGui::RadioButton("auto", c.autoLevel))
        c.autoLevel = true, changed = true;
    ImGui::SameLine();
    if (ImGui::RadioButton("fixed", !c.autoLevel))
        c.autoLevel = false, changed = true;
    ImGui::SameLine();
    ImGui::TextDisabled(f.moving ? "(moving)" : "(still)");
    ImGui::TextUnformatted("mode");
    ImGui::SameLine();
    if (ImGui::RadioButton("blend", c.mode == 0))
        c.mode = 0, changed = true;
    ImGui::SameLine();
    if (ImGui::RadioButton("union", c.mode == 1))
        c.mode = 1, changed = true;

    const int shown = std::clamp(int(std::lround(c.level)), 0, std::max(levelCount - 1, 0));
    if (f.levels && shown < int(f.levels->size())) {
        const LevelInfo& li = (*f.levels)[size_t(shown)];
        ImGui::Text("%u primitives", li.primitives);
        if (li.measured)
            ImGui::Text("IoU %.4f  Hausdorff %.2f vox (%.4f)", li.iou, li.hausdorffVox,
                        li.hausdorffRel);
        else
            ImGui::TextDisabled("IoU and Hausdorff not measured");
    }
    // The model's error curve: IoU against the level, the current level marked.
    if (f.levels && levelCount > 1) {
        curve_.assign(size_t(levelCount), 0.f);
        for (int l = 0; l < levelCount; ++l)
            curve_[size_t(l)] =
                (*f.levels)[size_t(l)].measured ? float((*f.levels)[size_t(l)].iou) : 0.f;
        const float lo = *std::min_element(curve_.begin(), curve_.end());
        ImGui::PlotLines("##iou", curve_.data(), levelCount, 0, "IoU by level",
                         std::min(lo, 0.999f) - 0.001f, 1.0f, ImVec2(270, 70));
        const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
        const float pad = ImGui::GetStyle().FramePadding.x;
        const float x = a.x + pad + (b.x - a.x - 2 * pad) * (c.level / float(levelCount - 1));
        ImDrawList* draw = ImGui::GetWindowDrawList();
        draw->AddLine(ImVec2(x, a.y), ImVec2(x, b.y), IM_COL32(255, 200, 60, 255), 2.0f);
    }
    ImGui::Separator();

    // The sample passes of the picture so far (always a line: the panel keeps its layout).
    ImGui::Text("antialiasing: %d of %d samples", last ? last->settings.samplePass + 1 : 0,
                last ? last->samples : 0);
    ImGui::Text("%u live clients", f.liveClients);
    if (last && !last->clientTiles.empty()) {
        uint32_t most = 1;
        for (const auto& [name, tiles] : last->clientTiles)
            most = std::max(most, tiles);
        for (const auto& [name, tiles] : last->clientTiles) {
            char label[96];
            std::snprintf(label, sizeof label, "%u  %s", tiles, name.c_str());
            ImGui::ProgressBar(float(tiles) / float(most), ImVec2(270, 0), label);
        }
    }
    if (last)
        ImGui::Text("tiles %u  re-queued %u  dropped %llu", last->tiles, last->requeued,
                    static_cast<unsigned long long>(last->droppedTotal));
    if (!f.recording.empty())
        ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "REC %s", f.recording.c_str());
    ImGui::TextDisabled("HUD %.2f ms (median %.2f, with GL %.2f)", lastMs_, medianMs(),
                        finishedMs());
    ImGui::End();
    return changed;
}

} // namespace k10
