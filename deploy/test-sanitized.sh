#!/usr/bin/env bash
# Builds the asan-ubsan preset (CMakePresets.json) into build-asan/ and runs the unit,
# command-line and multi-process tests under AddressSanitizer and UndefinedBehaviorSanitizer.
# Part of the README's test command, so CI runs it. Usage: deploy/test-sanitized.sh
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
cmake --preset asan-ubsan >/dev/null
cmake --build --preset asan-ubsan
# Leaks are reported by the unit tests' own process; the servers stopped by signals exit
# through _exit paths where LeakSanitizer's report would only be noise.
ctest --preset asan-ubsan
