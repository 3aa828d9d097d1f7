# Ducking teacher with gait shaping: the "falls" bundle of checkpoints/ab_ducking_falls/C
# plus the opt-in gait terms of sparsetrav.tasks.ducking.gait (session 11,
# docs/decisions.md "Session 11: gait shaping terms"):
#   sparsetrav train ducking --config configs/train/ducking_walk.yaml --num-envs 256
# C's bundle (its README): balance assist faded by falls, std bounded at 0.6, windowed
# curriculum, success pays 200 and ends the episode, no lidar. C's run-only settings
# (env.sim.nthread=1, env.curriculum.initial_level=0.2857 to resume at level 2/7) are
# left to the command line.
# Gait terms (core.env.gait_rewards; rate terms: weight x dt per step, as legged_gym and
# mjlab scale theirs, so their weights carry over). Their weights come from humanoid /
# biped velocity tasks whose tracking reward is 1-2 per second; ducking's goal_tracking
# pays up to 10 per second, so where the sources differ the larger magnitude is taken:
#   feet_air_time     5.0  legged_gym cassie_config.py feet_air_time = 5. (base config and
#                          unitree_rl_gym g1/h1_config.py: 1.0); threshold 0.5 s as
#                          legged_gym legged_robot.py (air_time - 0.5); only while far
#                          from the goal (the terms' "moving")
#   feet_slip        -0.1  mjlab tasks/velocity/velocity_env_cfg.py foot_slip weight -0.1
#   base_orientation -1.0  unitree_rl_gym g1_config.py / h1_config.py orientation = -1.0
#                          (legged_gym form: projected gravity xy squared)
#   base_height     -10.0  unitree_rl_gym g1_config.py base_height = -10.0 (h1: -100);
#                          the low end: ducking must crouch under bars; target 0.81 m
#                          (PM-01 stand keyframe base 0.815 m)
#   single_stance    0.25  legged_gym cassie_config.py no_fly = 0.25 (1 foot loaded)
#   flight            0    listed, off: no source weight
task: ducking
exploration: {std_max: 0.6}
task_overrides: [lidar=false, success_bonus=200.0, end_on_success=true,
  balance_assist.fade_rule=falls,
  rewards.feet_air_time.weight=5.0, rewards.feet_slip.weight=-0.1,
  rewards.base_orientation.weight=-1.0, rewards.base_height.weight=-10.0,
  rewards.single_stance.weight=0.25]
env_overrides: [curriculum.rule=windowed]
