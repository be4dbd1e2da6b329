#include "hud.hpp"

#include <GLFW/glfw3.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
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

Hud::Hud(GLFWwindow* window) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr; // no imgui.ini written beside the user's files
    io.LogFilename = nullptr;
    ImGui::StyleColorsDark();
    ImGui::GetStyle().Alpha = 0.92f;
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL2_Init();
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
    while (messages_.size() > 4)
        messages_.pop_front();
}

bool Hud::wantsMouse() const {
    return (visible_ || help_) && ImGui::GetIO().WantCaptureMouse;
}

bool Hud::wantsKeyboard() const {
    return visible_ && ImGui::GetIO().WantTextInput;
}

bool Hud::draw(const HudFigures& f, HudControls& controls) {
    const auto now = Clock::now();
    while (!messages_.empty() && messages_.front().until < now)
        messages_.pop_front();
    if (!visible_ && !help_ && messages_.empty())
        return false; // nothing on screen: ImGui does not run
    const bool finish = draws_ % 30 == 15;
    if (finish)
        glFinish(); // the picture's own GL work is not the HUD's
    const auto t0 = Clock::now();
    ImGui_ImplOpenGL2_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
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
    ImGui_ImplOpenGL2_RenderDrawData(ImGui::GetDrawData());
    if (finish)
        glFinish();
    lastMs_ = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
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
