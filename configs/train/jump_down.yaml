# Jump-down teacher with the learning machinery of issue #20 (every switch is off by
# default):
#   sparsetrav train jump_down --config configs/train/jump_down.yaml --num-envs 256 --iterations 5000
# Std bounded at 0.6 falling to 0.3 by iteration 3000; the critic sees trigger, release and
# landed time; landing upright 0.5 s after the trigger (the suite's Down) pays 200 and ends
# the episode; 8 ladder levels moved by each env's success over its last 10 episodes; the
# landing terms pay only with no hook loaded (49 % of the committed teacher's were paid
# while it held the bar).
task: jump_down
exploration: {std_min: 0.05, std_max: 0.6, std_max_final: 0.3, schedule_iterations: 3000}
policy: {critic_extra_groups: [critic_state]}
task_overrides: [lidar=false, terrain_levels=8, success_bonus=200.0, end_on_success=true,
  success_hold_s=0.5, landing_hooks_free=true]
env_overrides: [curriculum.rule=windowed, curriculum.window=10, curriculum.promote_above=0.6,
  curriculum.demote_below=0.25]
