#!/usr/bin/env bash
# Farm benchmark on a private single-node Slurm cluster (local_slurm.sh):
#   1. wall time of a shot through the farm (record job, shading array, final
#      check) against one process rendering the same job, and the overhead
#      per array task;
#   2. record-pass segments: flicker at the seam against the one-segment run,
#      for several warm-up overlaps, against a path-traced reference.
# Prints markdown tables. Usage: bench_farm.sh TRC_BINARY [WORK_DIR]
set -euo pipefail

TRC=$(realpath "$1")
SRC=$(cd "$(dirname "$0")/../.." && pwd)
WORK=${2:-$(mktemp -d "${TMPDIR:-/tmp}/trc_bench_farm.XXXXXX")}
mkdir -p "$WORK"
WORK=$(realpath "$WORK")
CLUSTER=$WORK/slurm
trap '"$SRC/tools/farm/local_slurm.sh" stop "$CLUSTER" || true' EXIT
eval "$("$SRC/tools/farm/local_slurm.sh" start "$CLUSTER" --install)"
cd "$WORK"

SCENE=$SRC/scenes/cube_in_a_box/cube_in_a_box.trc.json
FRAMES=${FRAMES:-0-39}
CHUNK=${CHUNK:-5}
FLAGS=(--integrator trc --resolution ${RES:-96x72} --spp ${SPP:-64} --set /trc/delta_max=${DELTA:-10} --no-preview)
now() { date +%s.%N; }
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }
wait_final() {  # until the farm's final job has left the queue
  local id=$1
  while squeue -h -o %i | grep -qx "$id"; do sleep 0.05; done
}
farm() {  # farm DIR [flags]: submit and wait; prints the wall seconds
  local dir=$1
  shift
  local t0 out
  t0=$(now)
  out=$("$TRC" farm submit "$SCENE" --frames "$FRAMES" --chunk "$CHUNK" --dir "$WORK/$dir/farm" "${FLAGS[@]}" \
    --output "$WORK/$dir/f.####.exr" --record-cpus "$(nproc)" "$@" 2>"$WORK/$dir.submit.log")
  wait_final "${out##* }"
  [ -f "$WORK/$dir/farm/tasks/final.ok" ] || { echo "farm run $dir failed" >&2; exit 1; }
  awk "BEGIN { printf \"%.2f\", $(now) - $t0 }"
}

rm -rf single farm1 seg_* ref
# 1. One process (all cores) against the farm (one core per task, as many
#    tasks at once as cores).
t0=$(now)
"$TRC" render "$SCENE" --frames "$FRAMES" "${FLAGS[@]}" --output "$WORK/single/f.####.exr" --quiet 2>/dev/null
single=$(awk "BEGIN { printf \"%.2f\", $(now) - $t0 }")
farm_wall=$(farm farm1)
"$TRC" compare "$WORK/farm1/f.####.exr" "$WORK/single/f.####.exr" --out cmp_farm1 >/dev/null 2>&1
same=$(json cmp_farm1/summary.json 'd["overall"]["beauty"]["rmse"] == 0 and d["overall"]["indirect"]["rmse"] == 0')
report=$WORK/farm1/farm/report.json
tasks=$(json "$report" 'len(d["tasks"])')
slots=$(nproc)
record_s=$(/usr/bin/python3 - "$WORK/farm1/farm/tasks" <<'EOF'
import sys, os
d = sys.argv[1]
s = float(open(os.path.join(d, "record_0.started")).read().split()[0])
e = float(open(os.path.join(d, "record_0.ok")).read().split()[0])
print(f"{e - s:.2f}")
EOF
)
read -r shade_wall frame_s in_task per_task < <(json "$report" \
  '"%.2f %.2f %.3f %.3f" % (d["shading_wall_seconds"], d["frame_seconds"], sum(t["overhead_seconds"] for t in d["tasks"]) / len(d["tasks"]), (d["shading_wall_seconds"] * '"$slots"' - d["frame_seconds"]) / len(d["tasks"]))')

echo "## Farm against one process ($(basename "$SCENE") frames $FRAMES, ${FLAGS[*]}, chunk $CHUNK, $slots cores)"
echo
echo "| run | wall s |"
echo "|---|---|"
echo "| one process (\`trc render\`, $slots threads) | $single |"
echo "| farm: submit to final job done | $farm_wall |"
echo "| farm: record job ($slots threads) | $record_s |"
echo "| farm: shading array ($tasks tasks, $slots at a time, 1 thread each) | $shade_wall |"
echo
echo "Frames identical to the one-process run: $same. Frames' own render time in the array: $frame_s s."
echo "Overhead per array task: $per_task s (= (shading wall x $slots slots - frame seconds) / tasks:"
echo "dispatch, process start, scene and cache loading, tail idling); inside the task alone: $in_task s."
echo

# 2. Segments and their seams (SEAMS=0 skips them).
[ "${SEAMS:-1}" = 0 ] && exit 0
"$TRC" render "$SCENE" --frames "$FRAMES" --integrator path --resolution ${RES:-96x72} --spp ${REF_SPP:-1024} \
  --no-preview --output "$WORK/ref/f.####.exr" --quiet 2>/dev/null
first=${FRAMES%-*}
last=${FRAMES#*-}
seg=$(( (last - first + 1) / 2 ))
seam=$((first + seg))
echo "## Record-pass segments: flicker at the seam (frames $((seam - 1))-$seam), against path tracing at ${REF_SPP:-1024} spp"
echo
echo "| record pass | seam flicker | flicker over the shot | RMSE at the seam frame vs one segment |"
echo "|---|---|---|---|"
pair() {  # pair DIR A B -> flicker of frames A..B against the reference
  "$TRC" compare "$WORK/$1/f.####.exr" "$WORK/ref/f.####.exr" --frames "$2-$3" --out "cmp_$1_$2" >/dev/null 2>&1
  json "cmp_$1_$2/summary.json" '"%.5f" % d["overall"]["beauty"]["flicker"]'
}
others() {  # flicker over the whole shot
  "$TRC" compare "$WORK/$1/f.####.exr" "$WORK/ref/f.####.exr" --frames "$FRAMES" --out "cmp_$1_all" >/dev/null 2>&1
  json "cmp_$1_all/summary.json" '"%.5f" % d["overall"]["beauty"]["flicker"]'
}
vs_one() {
  "$TRC" compare "$WORK/$1/f.####.exr" "$WORK/farm1/f.####.exr" --frames "$seam" --out "cmp_$1_one" >/dev/null 2>&1
  json "cmp_$1_one/summary.json" '"%.5f" % d["overall"]["beauty"]["rmse"]'
}
echo "| one segment | $(pair farm1 $((seam - 1)) $seam) | $(others farm1) | 0 |"
for w in ${OVERLAPS:-0 5 10}; do
  farm "seg_$w" --segment "$seg" --overlap "$w" >/dev/null
  echo "| 2 segments, $w warm-up frames | $(pair "seg_$w" $((seam - 1)) $seam) | $(others "seg_$w") | $(vs_one "seg_$w") |"
done
