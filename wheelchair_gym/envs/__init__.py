"""Gymnasium environments; importing :mod:`wheelchair_gym` registers them."""

from gymnasium.envs.registration import register, registry

ENV_IDS: dict[str, dict] = {
    "wheelchair_gym/DDMRTrack-v0": {
        "robot": "lab_ddmr",
        "backend": "pybullet",
        "trajectory": "circle",
        "trajectory_kwargs": {"radius": 1.0, "speed": 0.2},
        "episode_length": 20.0,
    },
    "wheelchair_gym/WheelchairTrack-v0": {
        "robot": "power_wheelchair",
        "backend": "pybullet",
        "trajectory": "figure_eight",
        "trajectory_kwargs": {"size": 3.0, "speed": 0.8},
        "episode_length": 20.0,
    },
    "wheelchair_gym/WheelchairTrackResidual-v0": {
        "robot": "power_wheelchair",
        "backend": "pybullet",
        "trajectory": "figure_eight",
        "trajectory_kwargs": {"size": 3.0, "speed": 0.8},
        "episode_length": 20.0,
        "action_mode": "residual",
    },
}


def register_envs() -> None:
    """Register every id in :data:`ENV_IDS` (idempotent)."""
    for env_id, kwargs in ENV_IDS.items():
        if env_id not in registry:
            register(
                id=env_id,
                entry_point="wheelchair_gym.envs.tracking_env:TrackingEnv",
                vector_entry_point="wheelchair_gym.envs.tracking_env:TrackingVectorEnv",
                kwargs=kwargs,
            )


register_envs()
