#!/bin/bash
# Train every agent (residual_ppo, residual_ppo_velocity, ppo, sac; AGENTS=... for a subset or the
# real-plant configs, e.g. AGENTS="residual_ppo_stack_real") for seeds 0 1 2 (SEEDS=...), one run
# at a time, into $RUNS/<name>_s<seed> (RUNS=runs/training); a finished run is skipped and a
# killed one resumes. Wall-clock per run is appended to $RUNS/times.txt. Run from the repository
# root; WG=... names another wheelchair-gym command.
set -u
runs=${RUNS:-runs/training}
mkdir -p "$runs"
for seed in ${SEEDS:-0 1 2}; do
  for name in ${AGENTS:-residual_ppo residual_ppo_velocity ppo sac}; do
    out=$runs/${name}_s${seed}
    [ -f "$out/agent.zip" ] && continue
    start=$(date +%s.%N)
    nice -n 10 ${WG:-.venv/bin/wheelchair-gym} train \
      --config "$name" --seed "$seed" --out "$out" --quiet > "$out.log" 2>&1
    rc=$?
    end=$(date +%s.%N)
    echo "$name seed=$seed rc=$rc wall_s=$(echo "$end - $start" | bc)" >> "$runs/times.txt"
  done
done
