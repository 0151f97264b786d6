#!/bin/sh
# Runs the phenomena of issue 9 §3 (docs/findings.md, "Does the simulation behave like HRP-4?") on one plant
# and leaves databases, traces and the trace measures under results/phenomena/PLANT/.
#   scripts/phenomena.sh ideal|realistic|rigid      (rigid: realistic without the ankle bushes)
#   ENGINE=mujoco scripts/phenomena.sh PLANT        (the same in MuJoCo: results/phenomena-mujoco/PLANT/)
set -eu
plant=${1:?usage: scripts/phenomena.sh ideal|realistic|rigid}
case "$plant" in
  ideal) set -- simulation.plant.model=ideal ;;
  realistic) set -- simulation.plant.model=realistic ;;
  rigid) set -- simulation.plant.model=realistic simulation.plant.ankle.ankle_flexibility=false ;;
  *) echo "scripts/phenomena.sh: unknown plant '$plant' (ideal, realistic or rigid)" >&2; exit 2 ;;
esac
bin=${STAIRLAB:-build/stairlab}
engine=${ENGINE:-bullet}
set -- "$@" scene.engine=$engine
jobs=${JOBS:-1}  # sweeps share the machine: JOBS=2 on an idle one
out=results/phenomena/$plant
[ "$engine" = bullet ] || out=results/phenomena-$engine/$plant
mkdir -p "$out"
"$bin" sweep experiments/phenomena-kp-threshold.yaml "$@" --db "$out/kp.db" --jobs "$jobs" > "$out/kp.log"
if [ "$plant" = realistic ]; then
  for seed in 1 2; do
    "$bin" sweep experiments/phenomena-kp-threshold.yaml "$@" simulation.noise_seed=$seed \
      --db "$out/kp-seed$seed.db" --jobs "$jobs" > "$out/kp-seed$seed.log"
  done
  "$bin" sweep experiments/phenomena-kp-threshold.yaml "$@" scene.num_steps=5 simulation.duration_s=0 \
    --db "$out/kp-airbus.db" --jobs "$jobs" > "$out/kp-airbus.log"
fi
"$bin" sweep experiments/paper-fig4-com-admittance.yaml "$@" --db "$out/fig4.db" --jobs "$jobs" > "$out/fig4.log"
for kp in 5 30 45; do for cop in 0.005 0.01 0.02; do
  "$bin" run experiments/phenomena-kp-threshold.yaml "$@" stabilizer.dcm.kp=$kp \
    stabilizer.admittance.cop_x=$cop stabilizer.admittance.cop_y=$cop --trace "$out/kp$kp-cop$cop.csv" > /dev/null
done; done
seeds=0 firsts=right
if [ "$plant" = realistic ]; then seeds="0 1 2" firsts="right left"; fi
for first in $firsts; do for seed in $seeds; do for com in "0 0" "20 10"; do x=${com% *}; y=${com#* }
  f=$out/fig4-$first-com$x-seed$seed
  "$bin" run experiments/paper-fig4-com-admittance.yaml "$@" stabilizer.admittance.com_x=$x \
    stabilizer.admittance.com_y=$y simulation.noise_seed=$seed gait.first_swing_foot=$first \
    --trace "$f.csv" --json > "$f.json"
done; done; done
for g in "1 10" "2 5"; do p=${g% *}; i=${g#* }
  "$bin" run experiments/phenomena-standing-push.yaml "$@" stabilizer.dcm.kp=$p stabilizer.dcm.ki=$i \
    --trace "$out/push-p$p-i$i.csv" --json > "$out/push-p$p-i$i.json"
  "$bin" run experiments/phenomena-standing-push.yaml "$@" stabilizer.dcm.kp=$p stabilizer.dcm.ki=$i \
    simulation.plant.pushes.0.force_x_n=0 --trace "$out/nopush-p$p-i$i.csv" --json > "$out/nopush-p$p-i$i.json"
done
"$bin" run experiments/paper-airbus-staircase.yaml "$@" --json --trace "$out/airbus.csv" > "$out/airbus.json"
python3 scripts/phenomena_trace.py osc "$out"/kp*.csv > "$out/osc.txt"
python3 scripts/phenomena_trace.py tilt "$out"/fig4-*.csv > "$out/tilt.txt"
python3 scripts/phenomena_trace.py push "$out"/push-*.csv "$out"/nopush-*.csv > "$out/push.txt"
