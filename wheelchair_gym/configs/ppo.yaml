# PPO from scratch: wheel torques a * 40 N m, no controller in the loop, randomised wheelchair task.
algorithm: PPO
env_id: wheelchair_gym/WheelchairTrack-v0
env_kwargs: {plant: ideal, backend: analytic}
n_envs: 16
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0, gamma: 0.99}
seeds: [0, 1, 2]
total_timesteps: 500000
policy: MlpPolicy
policy_kwargs: {net_arch: {pi: [64, 64], vf: [64, 64]}, activation_fn: tanh, log_std_init: -1.0}
hyperparameters:
  learning_rate: 3.0e-4
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
eval: {freq: 50000, seeds: [1000, 1001]}
checkpoint_freq: 50000
