# The shipped SAC config (wheelchair_gym/configs/sac.yaml) in rl-baselines3-zoo's format:
#   rl_zoo3 train --algo sac --env wheelchair_gym/WheelchairTrackResidual-v0 \
#       --gym-packages wheelchair_gym -conf <this file>
# The zoo cannot zero the mean layer (zero_init_action), so the agent starts near 2TSM
# (log_std_init -3, no random warm-up) rather than exactly at it. A test checks this against the
# config.
wheelchair_gym/WheelchairTrackResidual-v0:
  n_envs: 4
  n_timesteps: 60000
  policy: MlpPolicy
  normalize: "dict(norm_obs=True, norm_reward=True, clip_obs=10.0)"
  env_kwargs: {plant: ideal, backend: analytic, residual_fraction: 0.25}
  learning_rate: 3.0e-4
  buffer_size: 100000
  learning_starts: 0
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  target_entropy: -3.0
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-3.0)"
