# PPO from scratch on the real plant, velocity action mode: the agent commands (v, w) as
# a * (v_max, w_max) in place of the kinematic outer loop, and the base controller (2TSM) turns the
# command into wheel torques; no tracking law in the loop. Same task, randomisation and budget as
# residual_ppo_real.yaml. gSDE (use_sde): the command filter averages white action noise away;
# exploration noise that is a function of the state, resampled once per rollout, moves the return.
algorithm: PPO
env_id: wheelchair_gym/WheelchairTrack-v0
env_kwargs: {plant: real, backend: analytic, action_mode: velocity, floor_friction: [0.4, 0.9]}
n_envs: 16
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0, gamma: 0.99}
seeds: [0, 1, 2, 3, 4]
total_timesteps: 300000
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
  use_sde: true
eval: {freq: 50000, seeds: [1000, 1001, 1002]}
checkpoint_freq: 50000
