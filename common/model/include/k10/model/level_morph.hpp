#pragma once
// Geomorphs (paper §4): the ball set of a continuous level t in [0, L], L = levelCount() - 1.
// Between l = floor(t) and l + 1, with f = t - l, every ball of level l moves linearly from its
// level-l values to its level-(l + 1) values: a relaxed ball from its old to its new centre,
// radius and strength; a ball removed at l + 1 towards its parent (the survivor it contracts
// onto), taking the parent's centre and radius while its strength fades to zero. At f -> 1 the
// removed ball lies inside its parent with no weight, so the blend field and the union of balls
// both tend to level l + 1's: the surface changes continuously with t. Integer t gives exactly
// Model::levelBalls(t), the same bytes and so the same image as the integer level.
#include <string>

#include "k10/model/model.hpp"

namespace k10 {

// The finest level is 0, the coarsest L = levelCount() - 1.
inline double maxLevel(const Model& model) {
    return double(model.levelCount() - 1);
}

// Empty when t is a level of the model (finite, in [0, L]); else the problem, for an InputError
// that names the flag.
std::string levelProblem(const Model& model, double t);

// True when t is one of the model's stored levels (the morph is then that level, unchanged).
inline bool isStoredLevel(double t) {
    return t == double(int64_t(t));
}

// The balls of level t, in the order of level floor(t)'s balls (Model::levelBalls). Throws
// InputError("level t", ...) when levelProblem(model, t) is not empty.
BallSet morphBalls(const Model& model, double t);

// The blend kernel of level t: between levels with their own kernels, (k, eps) move linearly
// from level floor(t)'s to level floor(t) + 1's with the same f, so the surface stays continuous
// in t; an integer t gives exactly Model::levelKernel(t). Throws as morphBalls does.
BlendKernel morphKernel(const Model& model, double t);

} // namespace k10
