# The shipped PPO configs (wheelchair_gym/configs) in rl-baselines3-zoo's format, keyed by env id:
#   rl_zoo3 train --algo ppo --env wheelchair_gym/WheelchairTrackResidual-v0 \
#       --gym-packages wheelchair_gym -conf <this file>
# The zoo cannot zero the last policy layer (zero_init_action), so its residual agent starts near
# 2TSM (log_std_init -3) rather than exactly at it. A test checks these against the configs.

# = configs/ppo.yaml: wheel torques from scratch
wheelchair_gym/WheelchairTrack-v0:
  n_envs: 16
  n_timesteps: 500000
  policy: MlpPolicy
  normalize: "dict(norm_obs=True, norm_reward=True, clip_obs=10.0)"
  env_kwargs: {plant: ideal, backend: analytic}
  learning_rate: 3.0e-4
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, log_std_init=-1.0)"

# = configs/residual_ppo.yaml: a correction of at most 0.25 x the torque limit on top of 2TSM
wheelchair_gym/WheelchairTrackResidual-v0:
  n_envs: 16
  n_timesteps: 300000
  policy: MlpPolicy
  normalize: "dict(norm_obs=True, norm_reward=True, clip_obs=10.0)"
  env_kwargs: {plant: ideal, backend: analytic, residual_fraction: 0.25}
  learning_rate: 3.0e-4
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, log_std_init=-3.0)"
