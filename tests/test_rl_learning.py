"""A short training run learns: on a fixed easy scenario its evaluation beats step 0."""

from __future__ import annotations

import yaml

from wheelchair_gym.training import train

EASY = {
    "plant": "ideal",
    "backend": "analytic",
    "action_mode": "velocity",
    "randomize": False,
    "payload": 75.0,
    "trajectory": "line",
    "trajectory_kwargs": {"length": 2.0, "speed": 0.5, "ramp_time": 0.5},
    "episode_length": 3.0,
}
"""A 2 m straight line at 0.5 m/s: the untrained policy (mean command 0) stands still and loses
the path; driving forward is the lesson."""


def test_short_training_lowers_the_tracking_error(tmp_path):
    config = {
        "algorithm": "PPO",
        "env_id": "wheelchair_gym/WheelchairTrack-v0",
        "env_kwargs": EASY,
        "n_envs": 8,
        "total_timesteps": 12_000,
        "policy_kwargs": {"net_arch": [32, 32], "log_std_init": -1.0},
        # gSDE: white action noise is averaged away by the command filter; noise held over
        # a rollout is what moves the return
        "hyperparameters": {
            "n_steps": 32,
            "batch_size": 64,
            "n_epochs": 10,
            "learning_rate": 3e-3,
            "gamma": 0.98,
            "use_sde": True,
        },
        "eval": {"freq": 10**9, "seeds": [0]},
    }
    path = tmp_path / "easy.yaml"
    path.write_text(yaml.safe_dump(config))
    history = train(path, tmp_path / "out", progress=False, seed=0).history
    first, last = history[0], history[-1]
    assert (first["num_timesteps"], last["num_timesteps"]) == (0, 12_032)
    assert first["rmse_pos"] > 0.5  # standing still: the line runs away
    assert last["rmse_pos"] < 0.9 * first["rmse_pos"]
