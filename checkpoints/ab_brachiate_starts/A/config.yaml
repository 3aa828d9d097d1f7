task: brachiate
num_envs: 256
iterations: 7000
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
  std_min: 0.05
  std_max: 0.6
  std_max_final: 0.3
  schedule_start: 4350
  schedule_iterations: 2000
  joint_std_max: []
symmetry: {enabled: false, use_data_augmentation: true, use_mirror_loss: false, mirror_loss_coeff: 0.0}
task_overrides: [lidar=false, terrain_levels=8, success_bonus=400.0, end_on_success=true, hand_progress=trailing,
  progress_both_hooks=true]
env_overrides: [sim.nthread=1, curriculum.rule=windowed, curriculum.window=10, curriculum.promote_above=0.6,
  curriculum.demote_below=0.25]
