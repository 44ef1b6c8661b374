#!/usr/bin/env bash
# mediabench against the real POV-Ray 3.7.0.10 (apt-get install -y povray),
# per ray, on four oracle-style scenes (docs/performance.md).
#
# Each scene is rendered by POV-Ray at two image sizes with the same
# sampling settings and one thread; POV-Ray's per-ray cost is the
# difference in its reported trace time over the difference in pixels,
# which removes its start-up. mediabench replays the same rays (the same
# POV-Ray random stream, pixel for pixel) at the same two sizes, timed the
# same way. The ratio is POV-Ray's ns per ray over mediabench's.
#
# Usage: scripts/vs-povray.sh [repeats]   (default 3; the median is kept)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v povray >/dev/null || { echo "povray is not on PATH (apt-get install -y povray)" >&2; exit 2; }
repeats=${1:-3}
cargo build --release --quiet
mb=target/release/mediabench
scenes=tests/fixtures/oracle/scenes
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# version.pov without a command-line VER: a gradient absorbing and emitting.
sed 's/#version VER;/#version 3.7;/' "$scenes/version.pov" > "$tmp/gradient.pov"

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

pov_trace() { # file width height -> trace seconds (median of repeats)
    for _ in $(seq "$repeats"); do
        povray +L"$scenes" +I"$1" +O"$tmp/o.png" +FN16 +W"$2" +H"$3" +BS"$(( $2 > $3 ? $2 : $3 ))" \
            -A -D +WT1 +V File_Gamma=1.0 Display_Gamma=1.0 2>&1 |
            sed -n 's/.*Trace Time:.*(\([0-9.]*\) seconds).*/\1/p'
    done | median
}

mb_trace() { # scene width height -> trace seconds (median of repeats)
    for _ in $(seq "$repeats"); do
        "$mb" replay "$1" --profile pov-3.7.0 --pov-version 3.7 --pixels "${2}x${3}" |
            sed -n 's/^trace seconds *//p'
    done | median
}

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
echo "povray:  $(povray --version 2>&1 | grep -m1 'POV-Ray' || true)"
printf '%-10s %-10s %12s %12s %8s\n' scene sizes "POV ns/ray" "mb ns/ray" ratio
# scene, .pov file, small size, large size (defaults: method 3, samples 10,10)
while read -r name pov small large; do
    file=$scenes/$pov
    [ "$pov" = gradient.pov ] && file=$tmp/gradient.pov
    p1=$(pov_trace "$file" "$small" "$small"); p2=$(pov_trace "$file" "$large" "$large")
    m1=$(mb_trace "$name" "$small" "$small"); m2=$(mb_trace "$name" "$large" "$large")
    awk -v n="$name" -v s="$small" -v l="$large" -v p1="$p1" -v p2="$p2" -v m1="$m1" -v m2="$m2" 'BEGIN {
        d = l*l - s*s; pov = (p2 - p1) / d * 1e9; mb = (m2 - m1) / d * 1e9;
        printf "%-10s %-10s %12.1f %12.1f %8.2f\n", n, s "," l, pov, mb, pov / mb }'
done <<'LIST'
absemit absemit.pov 128 1024
version gradient.pov 128 768
spot1soft spot1soft.pov 128 768
spot8 spot8.pov 64 384
LIST
