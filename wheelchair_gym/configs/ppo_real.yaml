# PPO from scratch on the real plant, velocity action mode: the agent commands (v, w) as
# a * (v_max, w_max) in place of the kinematic outer loop, and a speed servo turns the command
# into wheel torques; no tracking law in the loop. Same task and randomisation as
# residual_ppo_real.yaml; the recipe of a search over reward, inner loop, action mode, history
# and exploration (training/NOTES.md):
# - base_controller lsm-bl: the 2TSM as a speed servo barely turns the real chair (0.03 rad/s
#   after 2 s at a 0.75 rad/s command: the caster scrub), the boundary-layer LSM gets 0.5.
# - tracking_scale 0.3 m, torque_rate_weight 1, max_tracking_error 0.5 m: an untrained policy
#   stands still and is 0.5 m behind within a second, where the default 0.1 m kernel is flat;
#   the default chattering weight (10) made the noisy commands' torque jumps the whole return.
# - squash_output with gSDE: a bounded mean (unbounded means saturated at +-1 and stopped
#   learning); gSDE's state-dependent noise survives the command filter, white noise does not.
# - 1M env steps (the residual agents: 300k): it starts from nothing.
algorithm: PPO
env_id: wheelchair_gym/WheelchairTrack-v0
env_kwargs: {plant: real, backend: analytic, action_mode: velocity, base_controller: lsm-bl, floor_friction: [0.4, 0.9], tracking_scale: 0.3, torque_rate_weight: 1.0, max_tracking_error: 0.5}
n_envs: 16
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0, gamma: 0.99}
seeds: [0, 1, 2, 3, 4]
total_timesteps: 1000000
policy: MlpPolicy
policy_kwargs: {net_arch: {pi: [64, 64], vf: [64, 64]}, activation_fn: tanh, log_std_init: -1.5, squash_output: true}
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
eval: {freq: 100000, seeds: [1000, 1001, 1002]}
checkpoint_freq: 100000
