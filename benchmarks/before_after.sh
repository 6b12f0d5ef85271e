#!/usr/bin/env bash
# Issue 14's before-and-after figures: the physics of 2026-12-15, da21722 settings (REF) beside today's
# defaults, one after another on this machine (benchmarks/README.md, "Physics cost: the new
# defaults"). About 30 min on the 2-core machine.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
REF="timestep_s=0.002 object_condim=none hand_condim=3 sleep_tolerance=none descend_speed_m_s=0.15 lift_speed_m_s=0.3"
REF_SETS=(); for s in $REF; do REF_SETS+=(--set "$s"); done
$PY benchmarks/profile_step.py --grasps 4 "${REF_SETS[@]}" --name profile_step_s7
$PY benchmarks/profile_step.py --grasps 4 --name profile_step
$PY benchmarks/scaling_sweep.py --grasps 16 --objects 10,30,50,80 --batches 8,32 --compare "$REF" --name scaling_sweep_s9
$PY benchmarks/mjx_cpu_steps.py --caps none,32 --warp --batch 8
OUT=${OUT:-/tmp/mogx_paper_rate}
rm -rf "$OUT/s7" "$OUT/now"
for run in s7 now; do
  sets=(); [ "$run" = s7 ] && sets=("${REF_SETS[@]}")
  start=$(date +%s)
  $PY -m mogx.collect --preset paper --max-attempts 32 "${sets[@]}" --quiet --out "$OUT/$run"
  end=$(date +%s)
  $PY - "$OUT/$run" $((end - start)) "$run" <<'PYEOF'
import sys, mogx.dataset
ds = mogx.dataset.open(sys.argv[1]); wall = int(sys.argv[2])
n, s = len(ds), int(ds["success"].sum())
print(f"paper preset, --max-attempts 32, {sys.argv[3]}: {n} attempts, {s} successes in {wall} s: "
      f"{n / wall:.2f} grasps/s, {s / wall:.3f} successes/s")
PYEOF
done
