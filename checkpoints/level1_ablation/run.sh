#!/bin/bash
# Level 1 (the paper's ranges, no balance assist), one part of the randomization off at a
# time: what makes each standing teacher fall? OUT=dir bash run.sh (default runs/level1_ablation).
cd "$(git rev-parse --show-toplevel)"
OUT=${OUT:-runs/level1_ablation}
D=env.randomization.disturbances
I=env.randomization.initial_state
run() { name=$1; R=$2; shift 2; echo "== $name $(date +%T)"
  OMP_NUM_THREADS=1 .venv/bin/sparsetrav evaluate "$R" --suite levels --levels 1 --episodes 64 \
    --no-validation --out "$OUT/$name" "$@" 2>&1 | tail -n 1; tail -n 1 "$OUT/$name/levels.md"; }
DUCK=checkpoints/ab_ducking_falls/C
run ducking_all $DUCK
run ducking_no_disturbances $DUCK --set $D.torso_force=0 --set $D.torso_torque=0 \
  --set "$D.push_lin_vel=[0,0,0]" --set $D.push_ang_vel=0
run ducking_no_initial_perturb $DUCK --set $I.base_position=0 --set $I.base_lin_vel=0 \
  --set $I.base_ang_vel=0 --set $I.joint_position=0 --set $I.joint_velocity=0
run ducking_no_dr $DUCK --set env.randomization.enabled=false
run ducking_walk_only $DUCK --set "task.terrain.clearance=[1.6,1.7]"
run jump_up_all checkpoints/ab_jump_up_falls/C
run jump_up_no_dr checkpoints/ab_jump_up_falls/C --set env.randomization.enabled=false
run jump_down_all checkpoints/jump_down
run jump_down_no_dr checkpoints/jump_down --set env.randomization.enabled=false
