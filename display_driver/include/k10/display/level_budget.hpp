#pragma once
// The frame-budget level of detail (issue 15 item 2): while the camera moves, the display picks
// the level t (continuous) and the render scale (share of the window's width and height) so that
// a frame takes about 1/F s; when the camera stops it refines to the user's level at full size.
//
// Cost model: a frame of P pixels at level t costs about k * P * log2(2 + n(t)) ms, where n(t) is
// the primitive count of level floor(t) (a geomorph between l and l + 1 still carries every ball
// of level l): a ray's cost grows with the depth of the ball hierarchy, slowly with n (the bunny
// at 256: 1.4 times the time per pixel at 5,871 primitives than at 59). k is learnt from
// the measured frame times (an average in the log domain, so one slow frame moves it little).
// The choices lie on one quality path, finest first: the scale drops from 1 to 1/2 at the user's
// level, then t rises to the coarsest level while the scale drops to 1/(2 sqrt 2), then the
// scale drops to its minimum.
// The controller solves for the point of the path whose predicted cost fills the budget, and
// moves its quality towards it by a fraction of the gap and only when the gap exceeds a dead band:
// no oscillation between two choices from frame to frame.
#include <cstdint>
#include <vector>

#include "k10/view/render_types.hpp"

namespace k10 {

struct BudgetChoice {
    double level = 0; // t in [0, L]
    double scale = 1; // share of the full width and height
    bool operator==(const BudgetChoice&) const = default;
};

class LevelBudget {
  public:
    struct Config {
        double fps = 30;         // frames per second to hold while moving (> 0)
        double minScale = 0.125; // smallest share of the width and height
        double deadBand = 0.04;  // quality gap (of [0, 1]) ignored
        double gain = 0.5;       // share of the gap closed per frame
        double maxRise = 0.05;   // most the quality rises in one frame
        double learnRate = 0.3;  // weight of a new frame time in the cost estimate
        double headroom = 0.9;   // share of 1/fps aimed at (frame times vary with the view)
    };

    // primitives[l]: level l's primitive count (l = 0 finest); at least one level.
    LevelBudget(Config config, std::vector<uint32_t> primitives);

    // The level the user asked for (refinement target and finest level chosen while moving).
    void setUserLevel(double t);
    double userLevel() const { return userLevel_; }
    double maxLevel() const { return double(primitives_.size() - 1); }

    // A frame rendered at `choice` for a full size of fullPixels took frameMs (display side).
    void observe(const BudgetChoice& choice, double fullPixels, double frameMs);
    // What the next frame of a moving camera should be, and the step towards it.
    BudgetChoice moving(double fullPixels);
    // The still camera: the user's level at full size.
    BudgetChoice still() const { return {userLevel_, 1.0}; }

    // Internals exposed for tests and logs.
    double quality() const { return quality_; }     // current point of the path, 1 = full
    double msPerUnit() const { return msPerUnit_; } // learnt k (0 until a frame was observed)
    double predictMs(const BudgetChoice& c, double fullPixels) const;
    BudgetChoice choiceAt(double quality) const;

  private:
    double work(const BudgetChoice& c, double fullPixels) const; // P * log2(2 + n(t))

    Config config_;
    std::vector<uint32_t> primitives_;
    double userLevel_ = 0;
    double quality_ = 1;
    double msPerUnit_ = 0;
};

// `full` with the choice's level and its size scaled (at least one pixel a side).
void budgetedSettings(FrameSettings& full, const BudgetChoice& choice);

} // namespace k10
