"""Actuators between a controller's torque command and the wheels.

``IdealTorque`` saturates the command. ``DCMotorActuator`` is the armature model of thesis 4.5.1,
``L di/dt = V - R i - Ke N phi'``, ``tau = N eta_g Kt i``, driven by a current loop whose voltage
is limited to the battery's; it is integrated exactly over each step with the voltage and wheel
speed held (zero-order hold), and returns the step's mean torque.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


class Actuator(Protocol):
    """Torque command -> applied wheel torque, for N robots of two wheels each."""

    def reset(self, n: int) -> None: ...

    def apply(self, torque_cmd: np.ndarray, wheel_speed: np.ndarray, dt: float) -> np.ndarray: ...


@dataclass
class IdealTorque:
    """Applied torque = command clipped to +-``limit`` N m."""

    limit: float

    def reset(self, n: int) -> None:
        """Stateless."""

    def apply(self, torque_cmd: np.ndarray, wheel_speed: np.ndarray, dt: float) -> np.ndarray:
        return np.clip(torque_cmd, -self.limit, self.limit)


@dataclass(frozen=True)
class MotorParams:
    """Brushed DC gearmotor (one per wheel).

    :param resistance: armature R, ohm.  :param inductance: armature L, H.
    :param kt: torque constant, N m/A.  :param ke: back-EMF constant, V s/rad.
    :param gear_ratio: N.  :param efficiency: eta_g of the gearbox.
    :param supply_voltage: battery voltage, V.  :param current_limit: A.
    """

    resistance: float
    inductance: float
    kt: float
    ke: float
    gear_ratio: float
    efficiency: float
    supply_voltage: float
    current_limit: float

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"MotorParams.{name} must be finite and > 0, got {value!r}")


@dataclass
class DCMotorActuator:
    """Torque command -> current reference -> deadbeat current loop.

    ``i_ref = clip(tau_cmd / (N eta Kt), +-current_limit)``; the loop applies the voltage that
    brings the current exactly to ``i_ref`` by the end of the step (from the exact solution
    ``i(dt) = i_ss + (i - i_ss) exp(-dt R / L)``, ``i_ss = (V - Ke N phi') / R``), clipped to
    +-V_supply, so at high wheel speed the back-EMF limits the torque as on a real chair.
    """

    motor: MotorParams

    def __post_init__(self) -> None:
        self._current = np.zeros((0, 2))

    @property
    def current(self) -> np.ndarray:
        """Armature currents, (N, 2), A."""
        return self._current

    def reset(self, n: int) -> None:
        self._current = np.zeros((n, 2))

    def apply(self, torque_cmd: np.ndarray, wheel_speed: np.ndarray, dt: float) -> np.ndarray:
        m = self.motor
        torque_per_amp = m.gear_ratio * m.efficiency * m.kt
        i_ref = np.clip(torque_cmd / torque_per_amp, -m.current_limit, m.current_limit)
        emf = m.ke * m.gear_ratio * wheel_speed
        i = self._current
        tau_e = m.inductance / m.resistance
        decay = np.exp(-dt / tau_e)
        wanted_ss = (i_ref - i * decay) / (1 - decay)
        voltage = np.clip(m.resistance * wanted_ss + emf, -m.supply_voltage, m.supply_voltage)
        i_ss = (voltage - emf) / m.resistance
        mean_current = i_ss + (i - i_ss) * (tau_e / dt) * (1 - decay)
        self._current = i_ss + (i - i_ss) * decay
        return torque_per_amp * mean_current
