# Brachiation teacher with the learning machinery of issue #20 (every switch is off by
# default):
#   sparsetrav train brachiate --config configs/train/brachiate.yaml --num-envs 256 --iterations 5000
# Std bounded at 0.6 falling to 0.3 by iteration 3000; the critic sees the stagnation timer
# and whether the goal was reached; reaching the goal pays 400 (a fall costs 400) and ends
# the episode; 8 ladder levels moved by each env's success over its last 10 episodes; hand
# progress of the trailing hook only and progress only while both hooks hold a bar (the
# committed teacher's one-handed swing collected 90 % of a success's progress).
task: brachiate
exploration: {std_min: 0.05, std_max: 0.6, std_max_final: 0.3, schedule_iterations: 3000}
policy: {critic_extra_groups: [critic_state]}
task_overrides: [lidar=false, terrain_levels=8, success_bonus=400.0, end_on_success=true,
  hand_progress=trailing, progress_both_hooks=true]
env_overrides: [curriculum.rule=windowed, curriculum.window=10, curriculum.promote_above=0.6,
  curriculum.demote_below=0.25]
