# Shared helpers for the command-line tests (sourced). $1 of the test script is build/bin.
set -u
BIN="${1:?usage: script.sh BIN_DIR}"
WORK="$(mktemp -d /tmp/k10-cli-XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
failures=0
checks=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { checks=$((checks + 1)); }
# json_get FILE EXPR: prints a field of a JSON file (python3 is part of the set-up).
json_get() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {'d': d}))" "$1" "$2"; }
expect_eq() { if [ "$1" = "$2" ]; then pass; else fail "$3: expected '$2', got '$1'"; fi; }
# expect_error EXIT_CODE PATTERN COMMAND...: the command must fail with that code, print one
# stderr line matching PATTERN, and leave no file matching $WORK/out*.
expect_error() {
  local code="$1" pattern="$2"; shift 2
  rm -f "$WORK"/out*
  "$@" >"$WORK/stdout" 2>"$WORK/stderr"
  local rc=$?
  if [ "$rc" != "$code" ]; then fail "'$*' exited $rc, expected $code ($(head -c 300 "$WORK/stderr"))"; return; fi
  if ! grep -q -- "$pattern" "$WORK/stderr"; then fail "'$*' stderr lacks '$pattern': $(head -c 300 "$WORK/stderr")"; return; fi
  if [ "$(grep -cv '^\[' "$WORK/stderr")" != 1 ]; then fail "'$*' should print exactly one error line: $(cat "$WORK/stderr")"; return; fi
  if ls "$WORK"/out* >/dev/null 2>&1; then fail "'$*' left an output file behind: $(ls "$WORK"/out*)"; return; fi
  pass
}
finish() { echo "$checks passed, $failures failed"; [ "$failures" = 0 ]; }
