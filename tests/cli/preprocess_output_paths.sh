#!/usr/bin/env bash
# Output files: checked before the work starts, written through a fresh temporary beside the
# target that never follows a planted link; detached volume data only from the header's folder.
source "$(dirname "$0")/lib.bash"
P="$BIN/k10-preprocess"
OUT="$WORK/out.k10"
# A bad output or report path fails at once (it used to run the whole build and then exit 1,
# the report case after writing the model).
start=$(date +%s%N)
expect_error 2 "/nonexistent/dir" "$P" build synth:torus --resolution 96 -o /nonexistent/dir/a.k10
expect_error 2 "/nonexistent/dir" "$P" build synth:torus --resolution 96 -o "$OUT" --report /nonexistent/dir/r.json
mkdir -p "$WORK/adir"
expect_error 2 "is a folder" "$P" build synth:torus --resolution 96 -o "$WORK/adir"
took_ms=$(( ($(date +%s%N) - start) / 1000000 ))
[ "$took_ms" -lt 3000 ] && pass || fail "bad output paths took $took_ms ms: the work ran first"
"$P" build synth:sphere --resolution 20 -o "$WORK/good.k10" --quiet || fail "build sphere"
expect_error 2 "/nonexistent/dir" "$P" export "$WORK/good.k10" --level 0 --format balls-csv -o /nonexistent/dir/b.csv
expect_error 2 "/nonexistent/dir" "$P" plot "$WORK/good.k10" -o /nonexistent/dir/p.svg

# A planted link at the old predictable temporary name (OUT.tmp.PID) and at the target itself:
# the victim file must stay untouched, the output must be a regular file, no temporary left.
echo "precious" > "$WORK/victim"
for pid in $(seq $$ $(($$ + 200))); do ln -sf "$WORK/victim" "$WORK/model.k10.tmp.$pid"; done
ln -sf "$WORK/victim" "$WORK/model.k10"
"$P" build synth:sphere --resolution 20 -o "$WORK/model.k10" --quiet || fail "build through links"
expect_eq "$(cat "$WORK/victim")" "precious" "the planted link's target"
[ -f "$WORK/model.k10" ] && [ ! -L "$WORK/model.k10" ] && pass || fail "model.k10 is not a regular file"
"$P" info "$WORK/model.k10" > /dev/null || fail "the model written over a link does not read"
left=$(find "$WORK" -maxdepth 1 -name '.model.k10.tmp.*' | wc -l)
expect_eq "$left" 0 "temporaries left beside the model"
rm -f "$WORK"/model.k10.tmp.*

# NRRD detached data: only in the header's folder unless --allow-data-anywhere.
mkdir -p "$WORK/hdr" "$WORK/elsewhere"
python3 -c "import sys; sys.stdout.buffer.write(bytes((i % 5 == 0) for i in range(512)))" > "$WORK/elsewhere/data.raw"
cp "$WORK/elsewhere/data.raw" "$WORK/hdr/data.raw"
hdr() { printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw\ndata file: %s\n\n' "$2" > "$1"; }
hdr "$WORK/hdr/in.nhdr" "data.raw"
"$P" build "$WORK/hdr/in.nhdr" -o "$WORK/in.k10" --quiet || fail "a data file beside its header"
hdr "$WORK/hdr/abs.nhdr" "$WORK/elsewhere/data.raw"
expect_error 2 "outside the header's folder" "$P" build "$WORK/hdr/abs.nhdr" -o "$OUT"
hdr "$WORK/hdr/up.nhdr" "../elsewhere/data.raw"
expect_error 2 "outside the header's folder" "$P" build "$WORK/hdr/up.nhdr" -o "$OUT"
ln -sf "$WORK/elsewhere/data.raw" "$WORK/hdr/link.raw"
hdr "$WORK/hdr/link.nhdr" "link.raw"
expect_error 2 "outside the header's folder" "$P" build "$WORK/hdr/link.nhdr" -o "$OUT"
"$P" build "$WORK/hdr/abs.nhdr" --allow-data-anywhere -o "$WORK/abs.k10" --quiet \
  || fail "--allow-data-anywhere did not allow the data file"
finish
