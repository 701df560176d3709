# Residual SAC on the real plant (same task, randomisation and correction bound as
# residual_ppo_real.yaml). zero_init_action zeroes the mean layer and sets the log-std layer's
# output to log_std_init; learning_starts 0 (no uniform-random warm-up actions): at step 0 the
# deterministic policy is 2TSM. target_entropy -3 keeps exploration near std 0.05. The reward's
# velocity-error term (weight 0.02) as in residual_ppo_real.yaml.
algorithm: SAC
env_id: wheelchair_gym/WheelchairTrackResidual-v0
env_kwargs: {plant: real, backend: analytic, residual_fraction: 0.25, floor_friction: [0.4, 0.9], velocity_error_weight: 0.02}
n_envs: 4
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0, gamma: 0.99}
seeds: [0, 1, 2, 3, 4]
total_timesteps: 60000
policy: MlpPolicy
policy_kwargs: {net_arch: [128, 128], log_std_init: -3.0}
zero_init_action: true
hyperparameters:
  learning_rate: 3.0e-4
  buffer_size: 100000
  learning_starts: 0
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  target_entropy: -3.0
  ent_coef: auto_0.01
eval: {freq: 20000, seeds: [1000, 1001, 1002]}
checkpoint_freq: 20000
