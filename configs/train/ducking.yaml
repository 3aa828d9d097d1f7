# Ducking teacher with the learning machinery of issue #20 (every switch is off by default):
#   sparsetrav train ducking --config configs/train/ducking.yaml --num-envs 256 --iterations 3000
# Std bounded at 0.6 falling to 0.3 by iteration 3000; the critic sees reached/touched;
# reaching the goal untouched pays 200 and ends the episode; its 8 terrain levels
# (curriculum_levels) moved by each env's success over its last 10 episodes.
# Mirrored copies of every mini-batch (rsl-rl symmetry augmentation, core.learn.symmetry).
task: ducking
exploration: {std_min: 0.05, std_max: 0.6, std_max_final: 0.3, schedule_iterations: 3000}
policy: {critic_extra_groups: [critic_state]}
symmetry: {enabled: true, use_data_augmentation: true}
task_overrides: [lidar=false, success_bonus=200.0, end_on_success=true]
env_overrides: [curriculum.rule=windowed, curriculum.window=10, curriculum.promote_above=0.6,
  curriculum.demote_below=0.25]
