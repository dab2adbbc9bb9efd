#!/usr/bin/env bash
# trc farm on a real single-node Slurm cluster (tools/farm/local_slurm.sh):
#   1. a tiny shot rendered by the farm (record pass, a shading array of four
#      tasks, the final check) has every frame, and its pixels equal a
#      single-process render of the same job;
#   2. one array task killed midway (scancel after its first frame): status
#      names it with its frames and log, the final job is cancelled (its
#      dependency can never be met), and resubmitting shades only the rest,
#      never rewriting a finished frame;
#   3. a truncated cache file is detected by its checksum and its record pass
#      runs again; the rebuilt frames equal the reference.
# Exit 77 (skipped) where Slurm cannot be started, except under CI=true,
# where that is a failure. Usage: test_farm.sh TRC_BINARY SOURCE_DIR
set -euo pipefail

TRC=$1
SRC=$2
WORK=$(mktemp -d "${TMPDIR:-/tmp}/trc_farm_test.XXXXXX")
CLUSTER=$WORK/slurm
cleanup() {
  "$SRC/tools/farm/local_slurm.sh" stop "$CLUSTER" || true
  rm -rf "$WORK"
}
trap cleanup EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

set +e
conf=$("$SRC/tools/farm/local_slurm.sh" start "$CLUSTER" --install)
rc=$?
set -e
if [ $rc -ne 0 ]; then
  if [ "${CI:-}" = true ]; then fail "Slurm must run under CI (local_slurm.sh exit $rc)"; fi
  [ $rc -eq 77 ] && { echo "SKIPPED: Slurm cannot be started on this machine"; exit 77; }
  exit $rc
fi
eval "$conf"
# The final job encodes the previews with ffmpeg where it is installed.
if ! command -v ffmpeg >/dev/null && [ "$(id -u)" = 0 ]; then
  { DEBIAN_FRONTEND=noninteractive apt-get install -y -q ffmpeg ||
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -q ffmpeg; }; } \
    >"$WORK/ffmpeg_install.log" 2>&1 || true
fi

cd "$WORK"
SCENE=$SRC/scenes/cube_in_a_box/cube_in_a_box.trc.json
# Shading costs ~0.3-0.5 s a frame (spp 512 at 64x48), so a task of four
# frames can be killed between its frames.
FLAGS=(--integrator trc --resolution 64x48 --spp 512 --set /ic/hemisphere_m=16 --set /ic/hemisphere_n=16
       --set /trc/delta_max=4)
FRAMES=0-15
NFRAMES=16

"$TRC" render "$SCENE" --frames $FRAMES "${FLAGS[@]}" --quiet --output ref/f.####.exr 2>ref.log

submit() { "$TRC" farm submit "$SCENE" --frames $FRAMES --chunk 4 --dir "$WORK/farm" "${FLAGS[@]}" --output out/f.####.exr "$@"; }
ids_of() { sed -n 's/^record \([0-9-]*\) shade \([0-9-]*\) final \([0-9]*\)$/\1 \2 \3/p' "$1"; }
wait_gone() {  # until none of these jobs is queued
  for _ in $(seq 1200); do
    squeue -h -o %i | grep -qE "^($(echo "$@" | tr ' ' '|'))(_|$)" || return 0
    sleep 0.1
  done
  fail "jobs $* still queued after 120 s"
}
same_pixels() {  # frames of out/ and ref/ identical (beauty and indirect)
  "$TRC" compare out/f.####.exr ref/f.####.exr --frames "$1" --out "cmp_$1" >/dev/null
  local nonzero
  nonzero=$(grep -E '"rmse": ' "cmp_$1/summary.json" | grep -vcE '"rmse": 0\.0,?$' || true)
  [ "$(grep -c '"rmse": ' "cmp_$1/summary.json")" -gt 0 ] && [ "$nonzero" = 0 ] ||
    fail "frames $1 differ from the single-process render: $(head -c 600 "cmp_$1/summary.json")"
}

# --- 1 + 2: the farm run, one task killed midway ---
submit >sub1.txt 2>sub1.log
read -r rec shade final < <(ids_of sub1.txt)
[ -n "$final" ] && [ "$rec" != - ] && [ "$shade" != - ] || fail "submission printed no job ids: $(cat sub1.txt sub1.log)"
# Task 1 shades frames 4-7: cancel it once frame 4 is written.
for _ in $(seq 1200); do [ -f out/f.0004.exr ] && break; sleep 0.05; done
[ -f out/f.0004.exr ] || fail "task 1 never wrote frame 4"
scancel "${shade}_1"
wait_gone "$rec" "$shade" "$final"
[ -f out/f.0007.exr ] && fail "task 1 finished before it was cancelled: no kill tested"
"$TRC" farm status "$WORK/farm" >status1.txt
grep -q "shade 1 *frames 4-7: failed (killed by a signal); log $WORK/farm/logs/shade.${shade}_1.log" status1.txt ||
  fail "status does not report the killed task: $(cat status1.txt)"
grep -q "final .*did not run (CANCELLED, DependencyNeverSatisfied)" status1.txt ||
  fail "the final job was not cancelled by its broken dependency: $(cat status1.txt)"
[ -f "$WORK/farm/tasks/final.started" ] && fail "the final job ran after a failed task"

# Resubmit: only task 1, no record pass; finished frames untouched.
declare -A before
for f in out/f.*.exr; do before[$f]=$(stat -c %Y.%y "$f"); done
submit >sub2.txt 2>sub2.log
read -r rec2 shade2 final2 < <(ids_of sub2.txt)
[ "$rec2" = - ] || fail "the record pass ran again though its cache file is whole"
grep -q "1 of 4 shading tasks" sub2.log || fail "resubmission did not shade only the missing chunk: $(cat sub2.log)"
wait_gone "$shade2" "$final2"
[ -f "$WORK/farm/tasks/final.ok" ] || fail "the final job did not succeed: $(cat "$WORK"/farm/logs/final.*.log)"
for f in "${!before[@]}"; do [ "$(stat -c %Y.%y "$f")" = "${before[$f]}" ] || fail "$f was rewritten"; done
[ "$(ls out/f.*.exr | wc -l)" = $NFRAMES ] || fail "frames missing: $(ls out)"
same_pixels $FRAMES
"$TRC" farm check "$WORK/farm" 2>/dev/null || fail "trc farm check fails on a complete job"
grep -q "\"frames_done\": $NFRAMES" "$WORK/farm/report.json" || fail "report: $(cat "$WORK/farm/report.json")"
grep -q "<table" "$WORK/farm/report.html" || fail "no report table"
if command -v ffmpeg >/dev/null; then
  n=$(ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 "$WORK/farm/preview.mp4")
  [ "$n" = $NFRAMES ] || fail "preview.mp4 has $n frames, not $NFRAMES"
  grep -q '<video src="preview.mp4"' "$WORK/farm/report.html" || fail "the report does not show the preview"
else
  grep -q "ffmpeg not found" "$WORK/farm/report.json" || fail "the report does not say ffmpeg is missing"
fi
"$TRC" farm status "$WORK/farm" | grep -q "frames    $NFRAMES of $NFRAMES on disk" || fail "status after completion"

# --- 3: a truncated cache file, two frames lost ---
cache=$WORK/farm/cache/records.trccache
truncate -s $(( $(stat -c %s "$cache") / 2 )) "$cache"
rm out/f.0014.exr out/f.0015.exr
submit >sub3.txt 2>sub3.log
grep -q "is not used (.*truncated or corrupt.*): its record pass runs again" sub3.log || fail "corrupt cache not reported: $(cat sub3.log)"
read -r rec3 shade3 final3 < <(ids_of sub3.txt)
[ "$rec3" != - ] || fail "no record pass for the corrupt cache"
wait_gone "$rec3" "$shade3" "$final3"
same_pixels 12-15

echo "PASS: farm run equals the single-process run; killed task resumed; corrupt cache rebuilt"
