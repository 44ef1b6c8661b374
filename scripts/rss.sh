#!/usr/bin/env bash
# Peak RSS and wall time of run, merge, report and compare on
# nightly-quick at a given trial count (docs/compare.md, "Memory by
# trials"). Runs two shards (--shard 1/2, 2/2), merges them, then
# `report` and `compare M M` on the merged directory (with time, so the
# time rows are tested too), each under /usr/bin/time; with FULL=1 also
# one unsharded run. Prints one line per step: the step, peak RSS (MB),
# wall (s), CPU user+system (s); then trial-errors.csv's size and bytes
# per trial and cell.
#
#   scripts/rss.sh TRIALS [WORKDIR]
#
# MEDIABENCH names the binary (default target/release/mediabench).
set -euo pipefail
trials=${1:?usage: scripts/rss.sh TRIALS [WORKDIR]}
work=${2:-results/rss-$trials}
bin=${MEDIABENCH:-target/release/mediabench}
[ -x "$bin" ] || { echo "rss: no binary $bin (cargo build --release)" >&2; exit 2; }
case $trials in ''|*[!0-9]*|0) echo "rss: TRIALS must be a positive integer" >&2; exit 2;; esac
rm -rf "$work"
mkdir -p "$work"
measure() {
  local name=$1; shift
  /usr/bin/time -f "%M %e %U %S" -o "$work/$name.time" "$@" >"$work/$name.log" 2>&1 || {
    echo "rss: $name failed (see $work/$name.log)" >&2; exit 1; }
  awk -v n="$name" '{ printf "%-8s %7.1f MB %8.2f s wall %8.2f s CPU\n", n, $1/1024, $2, $3+$4 }' "$work/$name.time"
}
echo "trials $trials, load $(cut -d' ' -f1-3 /proc/loadavg)"
if [ "${FULL:-0}" = 1 ]; then
  measure run "$bin" run --trials "$trials" --out "$work/full"
fi
measure shard1 "$bin" run --trials "$trials" --shard 1/2 --out "$work/s1"
measure shard2 "$bin" run --trials "$trials" --shard 2/2 --out "$work/s2"
measure merge "$bin" merge "$work/s1" "$work/s2" --out "$work/m"
measure report "$bin" report "$work/m"
measure compare "$bin" compare "$work/m" "$work/m"
bytes=$(stat -c %s "$work/m/trial-errors.csv")
cells=$(($(wc -l <"$work/m/summary.csv") - 1))
awk -v b="$bytes" -v t="$trials" -v c="$cells" \
  'BEGIN { printf "trial-errors.csv %.1f MB, %.1f bytes per trial and cell (%d cells)\n", b/1e6, b/(t*c), c }'
echo "load $(cut -d' ' -f1-3 /proc/loadavg)"
