#include "k10/display/level_budget.hpp"

#include <algorithm>
#include <cmath>

#include "k10/util/check.hpp"

namespace k10 {

LevelBudget::LevelBudget(Config config, std::vector<uint32_t> primitives)
    : config_(config), primitives_(std::move(primitives)) {
    K10_CHECK(!primitives_.empty(), "a level budget needs at least one level");
    K10_CHECK(config_.fps > 0, "frames per second must be positive");
    config_.minScale = std::clamp(config_.minScale, 0.01, 0.5);
}

void LevelBudget::setUserLevel(double t) {
    userLevel_ = std::clamp(t, 0.0, maxLevel());
}

double LevelBudget::work(const BudgetChoice& c, double fullPixels) const {
    const size_t l = size_t(std::clamp(std::floor(c.level), 0.0, maxLevel()));
    const double n = std::max<double>(1, primitives_[l]);
    return std::max(1.0, fullPixels * c.scale * c.scale) * std::log2(2.0 + n);
}

double LevelBudget::predictMs(const BudgetChoice& c, double fullPixels) const {
    return msPerUnit_ * work(c, fullPixels);
}

// The quality path, parametrised by q in [0, 1] in three equal thirds (from q = 1 down):
// scale 1 -> 1/2 at the user's level; level user -> L while the scale goes 1/2 -> 1/(2 sqrt 2)
// (half the pixels: a coarser level alone saves little, 1.4 times on the bunny, and a flat part
// of the path would let small changes of the measured times swing the level far); then scale
// -> min at L.
BudgetChoice LevelBudget::choiceAt(double q) const {
    q = std::clamp(q, 0.0, 1.0);
    const double top = userLevel_, bottom = maxLevel();
    if (q >= 2.0 / 3.0) {
        const double f = (1.0 - q) * 3.0; // 0 at q = 1, 1 at q = 2/3
        return {top, 1.0 - 0.5 * f};
    }
    const double mid = std::max(config_.minScale, 0.5 * std::sqrt(0.5));
    if (q >= 1.0 / 3.0) {
        const double f = (2.0 / 3.0 - q) * 3.0;
        return {top + (bottom - top) * f, 0.5 + (mid - 0.5) * f};
    }
    const double f = (1.0 / 3.0 - q) * 3.0;
    return {bottom, mid + (config_.minScale - mid) * f};
}

void LevelBudget::observe(const BudgetChoice& choice, double fullPixels, double frameMs) {
    if (!(frameMs > 0) || !std::isfinite(frameMs))
        return;
    const double k = frameMs / work(choice, fullPixels);
    if (!(msPerUnit_ > 0)) {
        msPerUnit_ = k;
        return;
    }
    // A frame off the estimate by more than 1.5 times is a change of the cluster (a client came
    // or went, the view turned to the busy side), not noise: learn it faster.
    const double error = std::log(k / msPerUnit_);
    const double rate = std::fabs(error) > std::log(1.5) ? 0.7 : config_.learnRate;
    msPerUnit_ *= std::exp(rate * error);
}

BudgetChoice LevelBudget::moving(double fullPixels) {
    if (msPerUnit_ <= 0) { // nothing measured yet: start half way down the scale
        quality_ = std::min(quality_, 5.0 / 6.0);
        return choiceAt(quality_);
    }
    const double budget = config_.headroom * 1000.0 / config_.fps;
    // The predicted cost falls as q falls: bisect for the best q within the budget.
    double target = 0;
    if (predictMs(choiceAt(1.0), fullPixels) <= budget) {
        target = 1;
    } else if (predictMs(choiceAt(0.0), fullPixels) < budget) {
        double lo = 0, hi = 1; // cost(lo) within the budget, cost(hi) beyond it
        for (int i = 0; i < 40; ++i) {
            const double mid = 0.5 * (lo + hi);
            (predictMs(choiceAt(mid), fullPixels) <= budget ? lo : hi) = mid;
        }
        target = lo;
    }
    const double gap = target - quality_;
    // Over the budget by more than 5 %: step down (at once when far: a frame far over budget is
    // what the user feels). Under it: step up only past the dead band, and gradually. Within
    // twice the dead band the target is taken whole, so the controller reaches it instead of
    // creeping towards it.
    const bool over = predictMs(choiceAt(quality_), fullPixels) > 1.05 * budget;
    // Rising is also limited to maxRise a frame: the views of an orbit differ in cost, and the
    // quality should not chase each one.
    if ((over && gap < 0) || gap > config_.deadBand) {
        const bool whole = gap < -0.25 || std::fabs(gap) <= 2 * config_.deadBand;
        quality_ += whole ? gap : std::min(config_.maxRise, config_.gain * gap);
    }
    quality_ = std::clamp(quality_, 0.0, 1.0);
    return choiceAt(quality_);
}

void budgetedSettings(FrameSettings& s, const BudgetChoice& choice) {
    // t in steps of 0.01: readable, and a settled budget asks for the very same level frame
    // after frame (the clients cache the last one).
    s.level = std::round(choice.level * 100.0) / 100.0;
    s.width = std::max(1, int(std::lround(s.width * choice.scale)));
    s.height = std::max(1, int(std::lround(s.height * choice.scale)));
}

} // namespace k10
