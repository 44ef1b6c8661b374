#!/usr/bin/env bash
# Regenerates the generated parts of docs/switches.md and docs/columns.md
# from the code (tests/docs.rs checks that they are current).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/release/mediabench
cargo build --release --quiet
replace() { # file begin-marker end-marker content-file
    python3 - "$1" "$2" "$3" "$4" <<'PY'
import sys
path, begin, end, new = sys.argv[1:]
s = open(path).read()
a = s.index(begin) + len(begin) + 1
b = s.index(end)
open(path, "w").write(s[:a] + open(new).read() + s[b:])
PY
}
tmp=$(mktemp)
"$bin" list switches > "$tmp"
replace docs/switches.md "<!-- BEGIN GENERATED TABLE -->" "<!-- END GENERATED TABLE -->" "$tmp"
"$bin" list columns > "$tmp"
replace docs/columns.md "<!-- BEGIN GENERATED TABLES -->" "<!-- END GENERATED TABLES -->" "$tmp"
rm -f "$tmp"
echo "docs regenerated"
