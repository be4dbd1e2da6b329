#!/usr/bin/env bash
# The sanitized stage of the README's test command (so CI runs it): builds the asan-ubsan preset
# (CMakePresets.json: clang 14 at -O1, AddressSanitizer + UndefinedBehaviorSanitizer, LeakSanitizer,
# K10_DCHECKs on) into build-asan/ and runs every unit test under it.
# What it covers and why only this: the unit tests drive the whole library stack in one process
# (EDT, skeleton, pyramid, model read/write with hostile files, the codec with hostile messages,
# the server and the client over inproc, the renderer), so one sanitized binary covers the code
# the multi-process tests run, in ~5 minutes of build on 2 cores. The fuzz corpora are already
# replayed under ASan + UBSan by the normal stage (fuzz.decoders). The processes and windows of
# tests/multiprocess are left out: under the sanitizers every binary would be built again (twice
# the build) and their timing-bound races would test the sanitizers' slowness, not K10.
# Usage: deploy/test-sanitized.sh
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
start=$(date +%s)
cmake --preset asan-ubsan > /dev/null
cmake --build --preset asan-ubsan
built=$(date +%s)
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
build-asan/bin/k10-unit-tests --no-version=true
echo "test-sanitized: unit tests under ASan + UBSan passed (build $((built - start)) s, tests $(($(date +%s) - built)) s)"
