#!/usr/bin/env bash
# Smoke test of the real viewer binary: start it under Xvfb on a bundled scene, wait until it has
# rendered a full frame, take a screenshot of the screen, check it is not blank, quit it by PID.
set -euo pipefail
cd "$(dirname "$0")/.."
viewer=${1:-target/debug/gse-viewer}
out=${2:-target/viewer-smoke.png}
display=:97
log=$(mktemp)
Xvfb "$display" -screen 0 1280x800x24 -nolisten tcp >/dev/null 2>&1 &
xvfb=$!
cleanup() { kill "${app:-}" "$xvfb" 2>/dev/null || true; rm -f "$log"; }
trap cleanup EXIT
sleep 1
DISPLAY=$display GSE_VIEWER_LOG=1 "$viewer" scenes/default.toml 2>"$log" &
app=$!
for _ in $(seq 1 120); do
    if grep -q "frame .* done" "$log"; then break; fi
    if ! kill -0 "$app" 2>/dev/null; then echo "viewer exited early:"; cat "$log"; exit 1; fi
    sleep 0.5
done
grep "frame .* done" "$log" || { echo "viewer did not finish a frame in 60 s:"; cat "$log"; exit 1; }
sleep 0.5
xwd -root -display "$display" | convert xwd:- "png:$out"
colours=$(convert "$out" -format %k info:)
echo "viewer smoke: screenshot $out has $colours distinct colours"
[ "$colours" -gt 200 ] || { echo "the screenshot looks blank"; exit 1; }
kill "$app"
wait "$app" 2>/dev/null || true
echo "viewer smoke: 1 passed, 0 failed"
