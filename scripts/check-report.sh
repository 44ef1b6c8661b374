#!/usr/bin/env bash
# Loads a report.html in headless Chromium, fails on any console message
# (errors, uncaught exceptions, failed loads), and takes a screenshot.
#
#   scripts/check-report.sh [REPORT_HTML [SCREENSHOT_PNG]]
#
# Defaults: results/nightly-quick/report.html and report-screenshot.png
# beside it. Exit codes: 0 clean, 1 console errors or no screenshot,
# 2 bad arguments, 77 Chromium is not installed (callers may skip).
set -euo pipefail

html=${1:-results/nightly-quick/report.html}
[ -f "$html" ] || { echo "check-report: no such file: $html" >&2; exit 2; }
html=$(cd "$(dirname "$html")" && pwd)/$(basename "$html")
shot=${2:-$(dirname "$html")/report-screenshot.png}

chromium=${CHROMIUM:-/usr/bin/chromium}
if ! [ -x "$chromium" ]; then
    chromium=$(command -v chromium || command -v chromium-browser || true)
fi
if [ -z "$chromium" ] || ! [ -x "$chromium" ]; then
    echo "check-report: Chromium not found (apt-get install -y chromium); skipped" >&2
    exit 77
fi

profile=$(mktemp -d)
log=$(mktemp)
dom=$(mktemp)
trap 'rm -rf "$profile" "$log" "$dom"' EXIT

flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run
       --disable-background-networking --disable-component-update --disable-sync
       --user-data-dir="$profile" --enable-logging=stderr --v=0 --hide-scrollbars)

rm -f "$shot"
timeout 120 "$chromium" "${flags[@]}" --dump-dom "file://$html" >"$dom" 2>"$log" || {
    echo "check-report: Chromium failed on $html" >&2; cat "$log" >&2; exit 1; }
timeout 120 "$chromium" "${flags[@]}" --screenshot="$shot" --window-size=1280,2000 \
    "file://$html" >/dev/null 2>>"$log" || {
    echo "check-report: Chromium failed to take the screenshot" >&2; cat "$log" >&2; exit 1; }

status=0
if grep -E ':CONSOLE|Uncaught' "$log" >&2; then
    echo "check-report: console messages while loading $html" >&2
    status=1
fi
if ! grep -q '<h1>mediabench report' "$dom"; then
    echo "check-report: the loaded page has no report heading" >&2
    status=1
fi
if ! [ -s "$shot" ]; then
    echo "check-report: no screenshot written" >&2
    status=1
fi
[ $status -eq 0 ] && echo "check-report: $html loads without console errors; screenshot $shot"
exit $status
