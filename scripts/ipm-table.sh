#!/usr/bin/env bash
# Iterations, status and final relative gap of both path-following variants on the public
# instances (docs/ipm.md §7). Usage: scripts/ipm-table.sh   (after cargo build --release)
set -u
cd "$(dirname "$0")/.."
bin=target/release/grasp
printf '| instance | Mehrotra: status | iters | rel. gap | objective | basic (sigma 0.3, gamma 0.9): status | iters | rel. gap |\n|---|---|---|---|---|---|---|---|\n'
row() {
  local cmd=$1 f=$2
  local m b
  m=$($bin "$cmd" "$f" --format json 2>/dev/null)
  b=$($bin "$cmd" "$f" --format json --variant basic --max-iter 500 2>/dev/null)
  python3 - "$f" "$m" "$b" <<'PY'
import json, sys, os
f, m, b = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
g = lambda v, k: ("%.1e" % v[k]) if v.get(k) is not None else "-"
o = ("%.9g" % m["objective"]) if m.get("objective") is not None else "-"
print(f"| {os.path.basename(f)} | {m['status']} | {m['iterations']} | {g(m,'gap_rel')} | {o} | {b['status']} | {b['iterations']} | {g(b,'gap_rel')} |")
PY
}
for f in truss1 truss3 theta1 mcp100 qap5 hinf1 control1 infp1 infd1; do row sdp crates/ipm/tests/data/sdplib/$f.dat-s; done
for f in afiro sc50a sc50b adlittle blend kb2 share2b; do row lp crates/ipm/tests/data/netlib/$f.mps; done
