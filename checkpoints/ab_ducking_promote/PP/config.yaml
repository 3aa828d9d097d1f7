task: ducking
num_envs: 256
iterations: 5000
seed: 0
num_steps_per_env: 24
save_interval: 25
ppo: {learning_rate: 0.0003, num_learning_epochs: 5, num_mini_batches: 4, clip_param: 0.2, gamma: 0.99,
  lam: 0.95, entropy_coef: 0.002, value_loss_coef: 1.0, max_grad_norm: 1.0, desired_kl: 0.01, schedule: fixed}
policy:
  actor_hidden: [256, 128, 128]
  critic_hidden: [256, 128, 128]
  activation: elu
  init_std: 0.5
  obs_normalization: true
  obs_groups: [proprio, command, privileged]
  critic_extra_groups: []
exploration:
  std_min: 0.0
  std_max: 0.6
  std_max_final: 0.0
  schedule_start: 0
  schedule_iterations: 0
  joint_std_max: []
symmetry: {enabled: false, use_data_augmentation: true, use_mirror_loss: false, mirror_loss_coeff: 0.0}
task_overrides: [lidar=false, success_bonus=200, end_on_success=true, balance_assist.fade_rule=falls,
  rewards.feet_air_time.weight=5.0, rewards.feet_slip.weight=-0.1, rewards.base_orientation.weight=-1.0,
  rewards.base_height.weight=-10.0, rewards.single_stance.weight=0.25, balance_assist.promote_max_scale=0.0]
env_overrides: [sim.nthread=1, curriculum.initial_level=0.4286, curriculum.rule=windowed]
