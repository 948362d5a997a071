"""The virtual torso wrench of paper Eq. 12 and the gravity term of Eq. 11.

F_x: adaptive sliding mode on the forward speed: e = v_d - v, s = de + lambda e,
     F_x = k_s s + c sat(s / phi), with the switching gain c adapted by
     dc/dt = gamma (|s| - phi), kept in [0, c_max] (the paper's "adaptive" sliding mode;
     its Eq. 12 prints F_x = s + sat(s) c with unit gains).
F_z: PD on the torso height plus the feed-forward m_b z''_d.
N_x, N_y: PD on roll and pitch. N_z, the yaw moment, is yaw_control.py's (it acts on the
whole robot through the wheels, not on the torso alone): 0 here.
All in the natural frame (x along the heading, z up). The gravity term G_b (Eq. 11)
is added when the wrench is expressed in the torso frame: see :func:`torso_frame_b`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheelleg_common.params import spec


@dataclass(frozen=True)
class WrenchGains:
    """Gains of Eq. 12.

    speed_lambda [1/s], speed_gain k_s [kg], switching_gain c0 [N] (start value),
    switching_gain_max [N], switching_rate gamma [N s / m... per (m/s^2) s], boundary
    phi [m/s^2]; height kp [N/m], kd [N s/m]; roll/pitch kp [N m/rad], kd
    [N m s/rad].
    """

    speed_lambda: float = spec(
        "lambda of the sliding surface s = de + lambda e; 0 = derived from the URDF",
        "1/s", low=0.0)
    speed_gain: float = spec("k_s, the gain on s; 0 = derived from the URDF", "kg", low=0.0)
    switching_gain: float = spec(
        "c, the switching gain at the start; 0 = derived from the URDF", "N", low=0.0)
    switching_gain_max: float = spec(
        "bound of the adapted c; 0 = derived from the URDF", "N", low=0.0)
    switching_rate: float = spec(
        "gamma of dc/dt = gamma (|s| - phi); 0 = derived from the URDF", "N s/m", low=0.0)
    boundary: float = spec("phi, the boundary layer of sat(s / phi)", "m/s^2", low=0.0)
    height_kp: float = spec("torso height stiffness; 0 = derived from the URDF", "N/m", low=0.0)
    height_kd: float = spec("torso height damping; 0 = derived from the URDF", "N s/m", low=0.0)
    roll_kp: float = spec("roll stiffness; 0 = derived from the URDF", "N m/rad", low=0.0)
    roll_kd: float = spec("roll damping; 0 = derived from the URDF", "N m s/rad", low=0.0)
    pitch_kp: float = spec("pitch stiffness; 0 = derived from the URDF", "N m/rad", low=0.0)
    pitch_kd: float = spec("pitch damping; 0 = derived from the URDF", "N m s/rad", low=0.0)

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not value >= 0.0:
                raise ValueError(f"wrench gain {name} must be >= 0, got {value}")
        if not self.boundary > 0.0:
            raise ValueError(f"boundary must be > 0 m/s^2, got {self.boundary}")


@dataclass(frozen=True)
class WrenchTargets:
    """References and estimates that Eq. 12 compares (natural frame)."""

    speed_ref: float  # [m/s]
    accel_ref: float  # [m/s^2]
    speed: float  # [m/s]
    accel: float  # [m/s^2]
    height_ref: float  # [m]
    height_rate_ref: float  # [m/s]
    height_accel_ref: float  # [m/s^2]
    height: float  # [m]
    height_rate: float  # [m/s]
    roll_ref: float  # [rad]
    roll: float  # [rad]
    roll_rate: float  # [rad/s]
    pitch_ref: float  # [rad]
    pitch: float  # [rad]
    pitch_rate: float  # [rad/s]
    yaw_rate_ref: float  # [rad/s]
    yaw_rate: float  # [rad/s]


class VirtualWrenchLaw:
    """Eq. 12, with the adaptive switching gain as its only state."""

    def __init__(self, gains: WrenchGains, torso_mass: float) -> None:
        self.gains = gains
        self.torso_mass = torso_mass
        self.switching_gain = gains.switching_gain

    def wrench(self, t: WrenchTargets, dt: float, adapt: bool = True) -> np.ndarray:
        """(F_x, F_y, F_z, N_x, N_y, N_z) [N, N m] in the natural frame, without gravity.

        dt [s] advances the adaptive gain when ``adapt`` (stance only)."""
        g = self.gains
        e = t.speed_ref - t.speed
        de = t.accel_ref - t.accel
        s = de + g.speed_lambda * e
        if adapt:
            self.switching_gain = _clip(
                self.switching_gain + g.switching_rate * (abs(s) - g.boundary) * dt,
                0.0, g.switching_gain_max)
        f_x = g.speed_gain * s + self.switching_gain * _clip(s / g.boundary, -1.0, 1.0)
        f_z = (g.height_kp * (t.height_ref - t.height)
               + g.height_kd * (t.height_rate_ref - t.height_rate)
               + self.torso_mass * t.height_accel_ref)
        n_x = g.roll_kp * (t.roll_ref - t.roll) - g.roll_kd * t.roll_rate
        n_y = g.pitch_kp * (t.pitch_ref - t.pitch) - g.pitch_kd * t.pitch_rate
        return np.array([f_x, 0.0, f_z, n_x, n_y, 0.0])


def torso_frame_b(wrench_natural: np.ndarray, pitch: float, torso_mass: float,
                  gravity: float) -> np.ndarray:
    """b of Eq. 13: the wrench the legs must apply, F + G_b, in the torso frame.

    The force (F_x, 0, F_z + m_b g) of the natural frame rotated into the torso frame
    pitched by ``pitch`` (REP-103: positive nose down): G_b = m_b g (-sin, 0, cos) of
    the pitch, the paper's Eq. 11 term with its pitch sign convention. Moments are
    passed through (small roll)."""
    f_x, f_y, f_z, n_x, n_y, n_z = np.asarray(wrench_natural, dtype=float).tolist()
    f_z = f_z + torso_mass * gravity
    c, s = math.cos(pitch), math.sin(pitch)
    # v_torso = Ry(pitch)^T v_natural
    return np.array([c * f_x - s * f_z, f_y, s * f_x + c * f_z, n_x, n_y, n_z])


def _clip(value: float, low: float, high: float) -> float:
    """value limited to [low, high] (NaN stays NaN, as with np.clip)."""
    return min(max(float(value), low), high)
