#!/usr/bin/env bash
# trc bench end to end on a tiny size (the quick preset at 16x12, 3 frames, two
# scenes), twice: the second run reuses the references on disk. Then the HTML
# report is opened in headless Chromium (Debian's chromium, installed here
# when missing) and its DOM after load is checked: every image and plot
# loaded, every table number equals summary.json's. Bad input is refused.
# Exit 77 (skipped) where Chromium cannot be had, except under CI=true.
# Usage: test_report.sh TRC_BINARY SOURCE_DIR
set -euo pipefail
TRC=$1
SRC=$2
WORK=$(mktemp -d "${TMPDIR:-/tmp}/trc_report_test.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

if ! command -v chromium >/dev/null; then
  if [ "$(id -u)" = 0 ]; then
    { DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium ||
      { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium; }; } \
      >"$WORK/chromium_install.log" 2>&1 || true
  fi
  if ! command -v chromium >/dev/null; then
    [ "${CI:-}" = true ] && fail "chromium could not be installed under CI"
    echo "SKIPPED: chromium is not installed and cannot be installed here"
    exit 77
  fi
fi

bench() {
  "$TRC" bench quick --out "$WORK/out" --refs "$WORK/refs" --resolution 16x12 --frames 3 \
    --scenes cube_in_a_box,moving_light --scenes-dir "$SRC/scenes" >"$WORK/bench$1.md" 2>"$WORK/bench$1.log" ||
    fail "trc bench failed: $(tail -5 "$WORK/bench$1.log")"
}
bench 1
grep -q '"reused": false' "$WORK/out/summary.json" || fail "first run reused references it cannot have"
before=$(stat -c %y "$WORK"/refs/cube_in_a_box/*/f.0040.exr)
bench 2
grep -q '"reused": false' "$WORK/out/summary.json" && fail "second run rendered a reference again"
[ "$(stat -c %y "$WORK"/refs/cube_in_a_box/*/f.0040.exr)" = "$before" ] || fail "a reference was rewritten"
grep -q "^| cube_in_a_box | 24 |" "$WORK/bench2.md" || fail "no Table 2 row: $(cat "$WORK/bench2.md")"
# The second reference (the next seed): one more folder per scene, and the
# references' own noise, a positive number per scene, in the markdown too.
[ "$(ls -d "$WORK"/refs/cube_in_a_box/*/ | wc -l)" = 2 ] || fail "no second reference folder"
/usr/bin/python3 - "$WORK/out/summary.json" <<'PY' || fail "no references' own noise in the summary"
import json, sys
refs = json.load(open(sys.argv[1]))["references"]
assert set(refs) == {"cube_in_a_box", "moving_light"}, refs
for r in refs.values():
    for k in ("noise_rmse", "noise_rmse_indirect", "noise_flicker"):
        assert 0 < r[k] < 1, (k, r)
PY
grep -q "^| cube_in_a_box | .* |" "$WORK/bench2.md" && grep -q "references' own noise" "$WORK/bench2.md" ||
  fail "no references' noise table: $(cat "$WORK/bench2.md")"

chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking \
  --disable-component-update --disable-sync --user-data-dir="$WORK/chrome" --virtual-time-budget=10000 \
  --dump-dom "file://$WORK/out/report.html" >"$WORK/dom.html" 2>"$WORK/chromium.log" ||
  fail "chromium failed: $(tail -5 "$WORK/chromium.log")"
# 2 scenes x 19 Table 2 cells, 19 speed points x 5, 2 x 9 equal-time cells, 2 x 4 estimate
# cells, 2 x 4 reference-noise cells.
/usr/bin/python3 "$SRC/tests/report/check_report.py" "$WORK/dom.html" "$WORK/out/summary.json" 167 ||
  fail "the report as Chromium shows it does not hold up"

# Bad input: an unknown preset, an unknown scene, a folder with no summary.
set +e
"$TRC" bench nosuch >/dev/null 2>&1; [ $? -eq 2 ] || fail "unknown preset not refused"
"$TRC" bench quick --scenes nowhere --out "$WORK/x" >/dev/null 2>"$WORK/err.txt"; rc=$?
[ $rc -eq 2 ] && grep -q "no bench scene 'nowhere'" "$WORK/err.txt" || fail "unknown scene not refused: $(cat "$WORK/err.txt")"
"$TRC" report "$WORK/refs" >/dev/null 2>"$WORK/err.txt"; rc=$?
[ $rc -eq 2 ] && grep -q "summary.json" "$WORK/err.txt" || fail "report without a summary not refused"
set -e
echo "PASS: bench ran twice (references reused), report checked in Chromium"
