#!/usr/bin/env bash
# Issue 10 §4: runs experiments/paper-claims.yaml's three sweeps into one database and writes the
# report (101 distinct runs of 8 s simulated; about 4 minutes at --jobs 1). Resumable: run it
# again after an interruption. JOBS (default 2) sets --jobs; STAIRLAB the binary.
# Usage: scripts/paper-claims.sh [DB] [OUT_DIR] [extra key=value words for every sweep, e.g. simulation.plant.model=ideal]
set -euo pipefail
cd "$(dirname "$0")/.."
DB=${1:-results/paper-claims.db}
OUT=${2:-results/paper-claims-report}
shift $(( $# < 2 ? $# : 2 ))
STAIRLAB=${STAIRLAB:-build/stairlab}
FILE=experiments/paper-claims.yaml
JOBS=${JOBS:-2}
mkdir -p "$(dirname "$DB")"
# The paper's plan at every rise (above 0.185 m the gait would otherwise derive a higher apex, an
# earlier CoM lift and a tread setback: runner/experiment/SceneDerivation.h, issue 22).
paper_plan="gait.swing_height_m=0.24 gait.com_lift_before_s=0.3 gait.com_lift_after_s=0.6 gait.com_height_m=0.78 gait.tread_setback_m=0 gait.trailing_tread_setback_m=0 stabilizer.walking.chest_pitch_rad=0.2"
paper_admittance="stabilizer.dcm.kp=5 stabilizer.admittance.cop_x=0.01 stabilizer.admittance.cop_y=0.01"
# 1. kp x A_cop at 0.185 m (the file's own sweep): the conclusion's stability boundary.
"$STAIRLAB" sweep "$FILE" $paper_plan "$@" --db "$DB" --jobs "$JOBS"
# 2. Fig. 4: A_com (0, 0) against (20, 10) at four rises, 4 seed replicates (paired seeds).
"$STAIRLAB" sweep "$FILE" $paper_plan "$@" $paper_admittance sweep.mode=zip sweep.replicates=4 \
  scene.step_height_m=0.10,0.10,0.15,0.15,0.185,0.185,0.22,0.22 \
  stabilizer.admittance.com_x=0,20,0,20,0,20,0,20 stabilizer.admittance.com_y=0,10,0,10,0,10,0,10 \
  --db "$DB" --jobs "$JOBS"
# 3. kp x ki around the paper's (5, 20) at five rises: success maps, ranks, the highest step.
"$STAIRLAB" sweep "$FILE" $paper_plan "$@" stabilizer.admittance.cop_x=0.01 stabilizer.admittance.cop_y=0.01 sweep.mode=grid \
  scene.step_height_m=0.10,0.15,0.185,0.20,0.22 stabilizer.dcm.kp=3,5,8 stabilizer.dcm.ki=10,20,40 \
  --db "$DB" --jobs "$JOBS"
# 4. The rises just below the 0.24 m swing apex (the rule refuses a rise the apex does not clear),
#    paper's tuning and timing, 4 seed replicates: where the paper's tuning stops climbing.
"$STAIRLAB" sweep "$FILE" $paper_plan "$@" $paper_admittance sweep.mode=grid sweep.replicates=4 \
  scene.step_height_m=0.23,0.235 --db "$DB" --jobs "$JOBS"
"$STAIRLAB" report "$DB" --out "$OUT"
