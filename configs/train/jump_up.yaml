# Jump-up teacher with the learning machinery of issue #20 (every switch is off by default):
#   sparsetrav train jump_up --config configs/train/jump_up.yaml --num-envs 256 --iterations 5000
# Std bounded at 0.6 falling to 0.3 by iteration 3000 (the committed teachers drifted to
# 1.1-1.7); the critic sees the episode's timers; a hang of 0.5 s pays 200 and ends the
# episode; 8 ladder levels moved by each env's success over its last 10 episodes;
# progress only once both feet have been free 0.1 s (zero action's arm raise paid ~205).
# Mirrored copies of every mini-batch (rsl-rl symmetry augmentation, core.learn.symmetry).
task: jump_up
exploration: {std_min: 0.05, std_max: 0.6, std_max_final: 0.3, schedule_iterations: 3000}
policy: {critic_extra_groups: [critic_state]}
symmetry: {enabled: true, use_data_augmentation: true}
task_overrides: [lidar=false, terrain_levels=8, success_bonus=200.0, end_on_success=true,
  progress_feet_free_s=0.1]
env_overrides: [curriculum.rule=windowed, curriculum.window=10, curriculum.promote_above=0.6,
  curriculum.demote_below=0.25]
