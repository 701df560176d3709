#!/bin/bash
# Train every agent (residual_ppo, residual_ppo_velocity, ppo, sac; AGENTS=... for a subset)
# for seeds 0 1 2 (SEEDS=...), one run at a
# time, into runs/training/<name>_s<seed>; a finished run is skipped and a killed one resumes.
# Wall-clock per run is appended to runs/training/times.txt. Run from the repository root.
set -u
mkdir -p runs/training
for seed in ${SEEDS:-0 1 2}; do
  for name in ${AGENTS:-residual_ppo residual_ppo_velocity ppo sac}; do
    out=runs/training/${name}_s${seed}
    [ -f "$out/agent.zip" ] && continue
    start=$(date +%s.%N)
    nice -n 10 .venv/bin/wheelchair-gym train \
      --config "$name" --seed "$seed" --out "$out" --quiet > "$out.log" 2>&1
    rc=$?
    end=$(date +%s.%N)
    echo "$name seed=$seed rc=$rc wall_s=$(echo "$end - $start" | bc)" >> runs/training/times.txt
  done
done
