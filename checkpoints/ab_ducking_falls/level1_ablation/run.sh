#!/bin/bash
# Which part of the paper's randomization makes the ducking falls-bundle teacher fall at level 1?
cd "$(git rev-parse --show-toplevel)"
R=checkpoints/ab_ducking_falls/C
E=".venv/bin/sparsetrav evaluate $R --suite levels --levels 1 --episodes 64 --no-validation"
D=env.randomization.disturbances
I=env.randomization.initial_state
run() { name=$1; shift; echo "== $name $(date +%T)"; OMP_NUM_THREADS=1 nice -n 5 $E --out ${OUT:-runs/dr_ablation}/$name "$@" 2>&1 | tail -n 3; }
run all
run no_disturbances --set $D.torso_force=0 --set $D.torso_torque=0 --set "$D.push_lin_vel=[0,0,0]" --set $D.push_ang_vel=0
run no_initial_perturb --set $I.base_position=0 --set $I.base_lin_vel=0 --set $I.base_ang_vel=0 --set $I.joint_position=0 --set $I.joint_velocity=0
run no_dr --set env.randomization.enabled=false
run walk_only --set "task.terrain.clearance=[1.6,1.7]"
echo "== done $(date +%T)"
