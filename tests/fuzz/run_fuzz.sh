#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, ASan + UBSan) in a sub-build and runs each for a
# bounded time from the committed seeds (tests/fuzz/corpus/NAME/, never written to: new inputs go
# to a scratch copy). Fails on any crash, sanitizer report, leak, timeout or escaped exception;
# prints executions per target. Usage: run_fuzz.sh SUB_BUILD_DIR [SECONDS_PER_TARGET]
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
sub=${1:?usage: run_fuzz.sh SUB_BUILD_DIR [SECONDS]}
seconds=${2:-${K10_FUZZ_SECONDS:-8}}
work=$(mktemp -d "${TMPDIR:-/tmp}/k10-fuzz-run.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "fuzz: FAIL: $*" >&2; exit 1; }
for tool in clang-14 clang++-14; do
    command -v $tool > /dev/null || fail "$tool is missing (deploy/setup.sh installs clang-14 and libclang-rt-14-dev)"
done
start=$(date +%s)
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S "$here" -B "$sub" -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    "${launcher[@]}" > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configure"; }
cmake --build "$sub" -j2 > "$work/build.log" 2>&1 || { tail -n 40 "$work/build.log"; fail "build"; }
built=$(date +%s)
echo "fuzz: sanitized build in $((built - start)) s"
status=0
total=0
for seeds in "$here"/corpus/*/; do
    name=$(basename "$seeds")
    target=$sub/fuzz_$name
    [ -x "$target" ] || fail "no target fuzz_$name for corpus/$name"
    mkdir -p "$work/corpus/$name" "$work/artifacts/$name"
    # -rss_limit_mb also bounds single allocations: a reader that allocates what a header claims
    # before checking it fails here.
    "$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -seed=1 \
        -print_final_stats=1 -close_fd_mask=1 -artifact_prefix="$work/artifacts/$name/" \
        "$work/corpus/$name" "$seeds" > "$work/$name.log" 2>&1
    rc=$?
    runs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$work/$name.log" | tail -n 1 | awk '{print $2}')
    printf 'fuzz: %-14s %8s executions in %s s, exit %s\n' "$name" "${runs:-?}" "$seconds" "$rc"
    total=$((total + ${runs:-0}))
    if [ "$rc" != 0 ]; then
        status=1
        grep -E -A30 'ERROR:|runtime error|deadly signal|uncaught|Timeout|out-of-memory' "$work/$name.log" | head -n 60
        for a in "$work/artifacts/$name"/*; do
            [ -f "$a" ] && echo "fuzz: $name crashing input (base64): $(base64 -w0 "$a" | head -c 2000)"
        done
    fi
done
echo "fuzz: $total executions over all targets, $(($(date +%s) - start)) s including the build"
[ "$status" = 0 ] || fail "a target found a bug (see above)"
