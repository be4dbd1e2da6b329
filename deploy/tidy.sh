#!/usr/bin/env bash
# Runs clang-tidy (.clang-tidy) on the C++ files changed against a base (default: origin/main or
# HEAD~1), using build/compile_commands.json. Usage: deploy/tidy.sh [BASE]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
base=${1:-$(git rev-parse --verify -q origin/main || git rev-parse HEAD~1)}
[ -f build/compile_commands.json ] || cmake -S . -B build -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
mapfile -t files < <(git diff --name-only --diff-filter=AM "$base" -- '*.cpp' | grep -v '^tests/' || true)
[ ${#files[@]} -gt 0 ] || { echo "tidy: no changed C++ sources against $base"; exit 0; }
echo "tidy: ${#files[@]} file(s) against $base"
clang-tidy -p build --quiet "${files[@]}"
