# Residual SAC on the real plant (same task, randomisation and correction bound as
# residual_ppo_real.yaml). zero_init_action zeroes the mean layer and sets the log-std layer's
# output to log_std_init; learning_starts 0 (no uniform-random warm-up actions): at step 0 the
# deterministic policy is 2TSM. The budget, the reward (with the velocity-error term 0.02), the
# exploration scale (log_std -2; target_entropy -1 holds the std near 0.13) and the one-second
# horizon (gamma 0.95) are residual_ppo_real.yaml's. 16 envs with 2 gradient steps per vector
# step (one update per 8 env steps) keep SAC's cost on this CPU near PPO's.
algorithm: SAC
env_id: wheelchair_gym/WheelchairTrackResidual-v0
env_kwargs: {plant: real, backend: analytic, residual_fraction: 0.25, floor_friction: [0.4, 0.9], velocity_error_weight: 0.02}
n_envs: 16
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0, gamma: 0.95}
seeds: [0, 1, 2, 3, 4]
total_timesteps: 300000
policy: MlpPolicy
policy_kwargs: {net_arch: [128, 128], log_std_init: -2.0}
zero_init_action: true
hyperparameters:
  learning_rate: 3.0e-4
  buffer_size: 300000
  learning_starts: 0
  batch_size: 256
  tau: 0.005
  gamma: 0.95
  train_freq: 1
  gradient_steps: 2
  target_entropy: -1.0
  ent_coef: auto_0.01
eval: {freq: 50000, seeds: [1000, 1001, 1002]}
checkpoint_freq: 50000
