"""The PyBullet world: URDF assets with the payload written in, terrain, wheel torques, rolling
resistance, pushes, state with the force-angle stability margin, and headless images
(docs/pybullet.md). The only package, with :mod:`wheelchair_gym.envs.pybullet_backend`, that
imports pybullet."""

from wheelchair_gym.pybullet_sim.assets import asset_path, urdf_with_payload
from wheelchair_gym.pybullet_sim.world import PybulletWorld, RobotState, gravity_vector

__all__ = ["PybulletWorld", "RobotState", "asset_path", "gravity_vector", "urdf_with_payload"]
