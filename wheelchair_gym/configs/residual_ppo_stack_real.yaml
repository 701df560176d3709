# Residual PPO with history on the real plant: a bounded correction on top of the 2TSM torque,
# trained on the analytic backend with every real-plant parameter (drive, latency, encoders, calibration,
# casters, friction) and the user drawn per episode (randomize), floors from wet to dry.
# The agent sees the estimated pose and measured speeds only (docs/architecture.md §1), here its
# last 6 observation frames (obs_history: 60 ms, beyond the 20-50 ms latency), so that it can
# know the torques still in the latency line and filter the 2TSM's chattering.
# zero_init_action: at step 0 the deterministic policy is 2TSM; log_std_init -2 (std 0.14, 1.4 N m).
# Reward: the env's plus velocity_error_weight 0.02 (-0.02 (|e_v| / 0.01 m/s + |e_w| / 0.01 rad/s)):
# without it the 2TSM's own torque-rate penalty dominates the return and PPO trades tracking for
# smoothness (training/NOTES.md). gamma 0.95 and gae_lambda 0.9: a residual's effect on the
# error is over within a second; the shorter horizon lets the value function follow.
algorithm: PPO
env_id: wheelchair_gym/WheelchairTrackResidual-v0
env_kwargs: {plant: real, backend: analytic, residual_fraction: 0.25, floor_friction: [0.4, 0.9], obs_history: 6, velocity_error_weight: 0.02}
n_envs: 16
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0, gamma: 0.95}
seeds: [0, 1, 2, 3, 4]
total_timesteps: 300000
policy: MlpPolicy
policy_kwargs: {net_arch: {pi: [64, 64], vf: [64, 64]}, activation_fn: tanh, log_std_init: -2.0}
zero_init_action: true
hyperparameters:
  learning_rate: 3.0e-4
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
eval: {freq: 50000, seeds: [1000, 1001, 1002]}
checkpoint_freq: 50000
