#!/bin/sh
# Instructions per whole solve (valgrind callgrind, independent of the machine's load), ours
# and Clarabel's, for benchmark cases: (count of N+1 solves − count of 1 solve) / N.
# Usage: scripts/instructions.sh [N] [case ...]   (cases as in benches/common/mod.rs)
#        OURS_ONLY=1 scripts/instructions.sh ...  skips Clarabel (twice as fast, for one change
#        against the next; KKT=sep|dense as in examples/profile.rs)
set -e
cd "$(dirname "$0")/.."
n=${1:-20}
[ $# -gt 0 ] && shift
cargo build --release -q --example profile
bin=target/release/examples/profile
count() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 | sed -n 's/.*Collected : //p'; }
[ $# -gt 0 ] || set -- "thesis LP" "thesis SDP" "point-cone m=4" "point-cone m=16" "point-cone m=64" "point-cone m=256" "point-pyramid m=64"
if [ -n "$OURS_ONLY" ]; then printf '%-22s %14s\n' case ours; else
    printf '%-22s %14s %14s %8s\n' case ours clarabel ratio; fi
for c in "$@"; do
    o1=$(count $bin "$c" 0); oN=$(count $bin "$c" "$n")
    if [ -n "$OURS_ONLY" ]; then
        awk -v c="$c" -v o1="$o1" -v oN="$oN" -v n="$n" 'BEGIN {
            printf "%-22s %14.0f\n", c, (oN - o1) / n }'
        continue
    fi
    c1=$(count $bin "$c" 1 clarabel); cN=$(count $bin "$c" $((n + 1)) clarabel)
    awk -v c="$c" -v o1="$o1" -v oN="$oN" -v c1="$c1" -v cN="$cN" -v n="$n" 'BEGIN {
        o = (oN - o1) / n; k = (cN - c1) / n;
        printf "%-22s %14.0f %14.0f %8.2f\n", c, o, k, k / o }'
done
