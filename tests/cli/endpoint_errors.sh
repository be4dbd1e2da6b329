#!/usr/bin/env bash
# Endpoint errors of the server, the client and the display: a malformed endpoint, an unknown
# host, a port in use, an endpoint beyond loopback without --insecure. Each is one line naming
# the flag and the endpoint, exit 2; with --insecure exactly one warning line is printed.
source "$(dirname "$0")/lib.bash"
S=$BIN/k10-image-server
C=$BIN/k10-raytracer
D=$BIN/k10-display
ipc=ipc://$WORK/d.sock
expect_error 2 "^k10-image-server: --clients: endpoint 'tcp://127.0.0.1:70000' has a bad port" \
  "$S" --clients tcp://127.0.0.1:70000 --display "$ipc"
expect_error 2 "^k10-image-server: --display: endpoint 'udp://x:1' has an unknown transport" \
  "$S" --clients tcp://127.0.0.1:1 --display udp://x:1
expect_error 2 "^k10-image-server: --clients: endpoint '5599' reaches beyond this machine.*--insecure" \
  "$S" --clients 5599 --display "$ipc"
expect_error 2 "^k10-image-server: --clients: endpoint 'tcp://\*:5599' reaches beyond" \
  "$S" --clients 'tcp://*:5599' --display "$ipc"
expect_error 2 "^k10-raytracer: --server: cannot resolve host 'no-such-host.invalid'" \
  "$C" --server tcp://no-such-host.invalid:5599 --insecure
expect_error 2 "^k10-raytracer: --server: endpoint 'tcp://192.0.2.1:5599' reaches beyond this machine" \
  "$C" --server tcp://192.0.2.1:5599
expect_error 2 "^k10-raytracer: --server: endpoint 'tcp://\*:5599' cannot connect to '\*'" "$C" --server 'tcp://*:5599'
expect_error 2 "^k10-display: --server: endpoint 'tcp://192.0.2.1:5600' reaches beyond this machine" \
  "$D" --server tcp://192.0.2.1:5600 --headless --frames 1 --out "$WORK/out"
expect_error 2 "^k10-display: --server: endpoint 'localhost:5600' is not tcp://HOST:PORT" \
  "$D" --server localhost:5600 --headless --frames 1 --out "$WORK/out"

# A port in use: the second server names the flag and the endpoint.
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$S" --clients "tcp://127.0.0.1:$port" --display "$ipc" > "$WORK/first.log" 2>&1 &
first=$!
for _ in $(seq 1 250); do grep -q 'serving clients' "$WORK/first.log" && break; sleep 0.02; done
expect_error 2 "^k10-image-server: --clients: cannot bind 'tcp://127.0.0.1:$port': the port is already in use" \
  "$S" --clients "tcp://127.0.0.1:$port" --display "ipc://$WORK/d2.sock"
kill -TERM "$first"
wait "$first"

# --insecure: accepted, with exactly one warning line for both of the server's endpoints.
p1=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
p2=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$S" --clients "$p1" --display "tcp://*:$p2" --insecure > "$WORK/insecure.log" 2>&1 &
srv=$!
for _ in $(seq 1 250); do grep -q 'serving clients' "$WORK/insecure.log" && break; sleep 0.02; done
kill -TERM "$srv"
wait "$srv"
expect_eq "$(grep -c 'serving clients on tcp://\*:' "$WORK/insecure.log")" 1 "a bare port binds every interface"
expect_eq "$(grep -c 'neither encrypted nor authenticated' "$WORK/insecure.log")" 1 "one --insecure warning"
finish
