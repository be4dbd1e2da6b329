#!/usr/bin/env bash
# A client started without --model fetches it from the server (by hash, in chunks), checks it and
# renders identical pixels; a client holding a different model is refused with a message.
source "$(dirname "$0")/cluster_lib.bash" "$1"
make_model torus torus
make_model sphere sphere 24
start_server --model "$WORK/torus.k10" --tile 32
start_client 1
wait_for_log client1 "model fetched and verified" 20
headless "$WORK/out" --frames 4 --size 256x256
[ "$(json_get "$WORK/out/frames.json" 'min(f["clients"] for f in d["frames"])')" = 1 ] \
    || fail "the fetching client did not render"
check_identical "$WORK/torus.k10" "$WORK/out"
timeout 20 "$BIN/k10-raytracer" --server "$CLIENTS_EP" --model "$WORK/sphere.k10" \
    > "$LOGS/wrong-model.log" 2>&1
rc=$?
[ "$rc" = 2 ] || fail "a client with another model exited with $rc, expected 2"
grep -q "differs" "$LOGS/wrong-model.log" || fail "the refusal did not say why"
note "wrong-model client refused: $(grep differs "$LOGS/wrong-model.log" | head -1)"
