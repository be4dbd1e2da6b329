#!/usr/bin/env python3
"""Geomorph continuity on one model: the share of silhouette-mask pixels that differ between
level t and t + step, summed over a few t, must not grow as the step shrinks, and at step 0.05 must
stay under a bound; an integer t written as a real renders the same bytes as the integer.
Usage: geomorph_masks.py K10_RENDER MODEL.k10 LEVELS MODE VIEW WORKDIR MAX_PERCENT_AT_0.05"""
import os
import subprocess
import sys

render, model, levels, mode, view, work, bound = sys.argv[1:8]
levels, bound = int(levels), float(bound)
SIZE = 160


def mask(t):
    path = os.path.join(work, f"{os.path.basename(model)}-{mode}-{t:.4f}.pgm")
    if not os.path.exists(path):
        subprocess.run([render, model, "--level", repr(t), "--mode", mode, "--view", view,
                        "--size", f"{SIZE}x{SIZE}", "--mask", path, "--quiet"], check=True)
    data = open(path, "rb").read()
    return data[-SIZE * SIZE:]


def differ(a, b):
    return sum(1 for x, y in zip(a, b) if (x >= 128) != (y >= 128))


failures = 0
L = levels - 1
# Starting points spread over the pyramid, each with room for the largest step.
bases = [round(L * k / 4 + 0.13, 2) for k in range(4)]
bases = [b for b in bases if b + 0.8 <= L] or [0.0]
steps = [0.8, 0.4, 0.2, 0.1, 0.05]
totals = []
for s in steps:
    d = sum(differ(mask(b), mask(round(b + s, 4))) for b in bases)
    totals.append(d)
pct = [100.0 * d / (len(bases) * SIZE * SIZE) for d in totals]
print(f"{os.path.basename(model)} {mode}: bases {bases}, steps {steps}: differing mask pixels "
      + ", ".join(f"{p:.3f}%" for p in pct))
for i in range(1, len(steps)):
    if totals[i] > totals[i - 1]:
        print(f"FAIL: step {steps[i]} changes more pixels ({totals[i]}) than step {steps[i - 1]} "
              f"({totals[i - 1]})")
        failures += 1
if pct[-1] > bound:
    print(f"FAIL: step 0.05 changes {pct[-1]:.3f}% of the pixels, more than {bound}%")
    failures += 1
if totals[0] == 0:
    print("FAIL: the levels do not differ at all: the comparison proves nothing")
    failures += 1
obj = sum(1 for x in mask(bases[0]) if x >= 128)
if obj == 0 or obj == SIZE * SIZE:
    print("FAIL: the mask is empty or full")
    failures += 1
# An integer level given as a real is that level (same bytes).
whole = os.path.join(work, f"{os.path.basename(model)}-{mode}-whole.pgm")
subprocess.run([render, model, "--level", "1", "--mode", mode, "--view", view, "--size",
                f"{SIZE}x{SIZE}", "--mask", whole, "--quiet"], check=True)
if open(whole, "rb").read()[-SIZE * SIZE:] != mask(1.0):
    print("FAIL: --level 1.0 differs from --level 1")
    failures += 1
sys.exit(1 if failures else 0)
