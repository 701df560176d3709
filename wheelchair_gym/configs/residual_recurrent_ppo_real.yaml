# Recurrent residual PPO on the real plant (sb3-contrib's RecurrentPPO): residual_ppo_real's env,
# reward and optimiser, with an LSTM of 64 units before the policy and value heads in place of the
# observation history, so the agent can carry what the 20-50 ms of drive latency and the pose
# fixes hide (docs/architecture.md §1). n_steps 128 with 16 envs: 2048 steps per update, in
# sequences of 128 that the LSTM is trained through. The evaluator carries the LSTM state through
# each episode and starts it fresh at the next.
algorithm: RecurrentPPO
env_id: wheelchair_gym/WheelchairTrackResidual-v0
env_kwargs: {plant: real, backend: analytic, residual_fraction: 0.25, floor_friction: [0.4, 0.9], velocity_error_weight: 0.02}
n_envs: 16
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0, gamma: 0.95}
seeds: [0, 1, 2, 3, 4]
total_timesteps: 300000
policy: MlpLstmPolicy
policy_kwargs: {lstm_hidden_size: 64, net_arch: {pi: [64], vf: [64]}, activation_fn: tanh, log_std_init: -2.0}
zero_init_action: true
hyperparameters:
  learning_rate: 3.0e-4
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
eval: {freq: 50000, seeds: [1000, 1001, 1002]}
checkpoint_freq: 50000
