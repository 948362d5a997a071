"""Key points (Eq. 8) and the piecewise reference of one jump (Xin et al. 2023, §2, Fig. 2).

Heights are in metres, in the natural frame (z up, ground at 0); times in seconds
(the clock the planner is driven with, sim time in the node graph). The "wheel" is the
lowest point of the wheel (the paper's foot); its reference is given relative to the
torso CoM, so it is negative.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheelleg_common.plan import PiecewiseCubic
from wheelleg_common.reference import Phase

from wheelleg_planner.cubic import CubicSegment


@dataclass(frozen=True)
class JumpKeyPoints:
    """Heights [m], speeds [m/s] and durations [s] of a jump's key points p0..p4."""

    stand_height: float  # H0, torso CoM at p0 and p3/p4
    liftoff_height: float  # H1, torso CoM at p1
    retracted_height: float  # H_s, torso CoM to wheel bottom with the legs retracted
    obstacle_height: float  # H_pt, wheel bottom above the ground at the apex p2
    gravity: float  # g [m/s²]
    liftoff_speed: float  # v1, torso vertical speed at p1
    touchdown_speed: float  # v3, torso vertical speed (downwards) at p3
    takeoff_duration: float  # t01
    rise_duration: float  # t12
    fall_duration: float  # t23
    leg_factor: float = 0.0  # kappa of the whole-body ballistics, 0 = the paper's Eq. 8

    @classmethod
    def from_heights(
        cls, H0: float, H1: float, H_s: float, H_pt: float, g: float, leg_factor: float = 0.0
    ) -> JumpKeyPoints:
        """Eq. 8, generalized to legs of non-zero mass. Needs H0 < H1 < H_s + H_pt.

        The paper's Eq. 8 flies the torso ballistically. With legs, what flies
        ballistically is the whole robot's CoM; with the legs' CoM moving by kappa times
        the wheel's motion relative to the torso (``leg_factor`` = kappa = m_legs rho / M,
        rho the legs' CoM share of the wheel's motion), z_hat = z_torso + kappa z_wheel_rel
        is ballistic. Energy for z_hat from liftoff (wheel at -H1, moving at -v1) to the
        apex (wheel at -H_s, at rest) and from the apex to touchdown (wheel at -H0):

            v1 (1 - kappa) = sqrt(2 g (H_pt + H_s - H1 + kappa (H1 - H_s)))
            v3             = sqrt(2 g (H_pt + H_s - H0 + kappa (H0 - H_s)))

        with t12 = v1 (1 - kappa) / g, t23 = v3 / g, t01 = 2 (H1 - H0) / v1. kappa = 0 is
        Eq. 8 exactly."""
        if not (H0 < H1 < H_s + H_pt) or g <= 0.0 or not 0.0 <= leg_factor < 1.0:
            raise ValueError(
                f"Eq. 8 needs H0 < H1 < H_s + H_pt, g > 0, 0 <= leg_factor < 1: H0={H0}, "
                f"H1={H1}, H_s + H_pt={H_s + H_pt}, g={g}, leg_factor={leg_factor}"
            )
        k = leg_factor
        rise_speed = math.sqrt(2.0 * g * (H_pt + H_s - H1 + k * (H1 - H_s)))
        v1 = rise_speed / (1.0 - k)
        v3 = math.sqrt(2.0 * g * (H_pt + H_s - H0 + k * (H0 - H_s)))
        return cls(
            stand_height=H0,
            liftoff_height=H1,
            retracted_height=H_s,
            obstacle_height=H_pt,
            gravity=g,
            liftoff_speed=v1,
            touchdown_speed=v3,
            takeoff_duration=2.0 * (H1 - H0) / v1,
            rise_duration=rise_speed / g,
            fall_duration=v3 / g,
            leg_factor=k,
        )

    @property
    def apex_height(self) -> float:
        """H2 = H_s + H_pt, torso CoM at the apex [m]."""
        return self.retracted_height + self.obstacle_height

    @property
    def flight_duration(self) -> float:
        """Wheels off the ground, t12 + t23 [s]."""
        return self.rise_duration + self.fall_duration

    @property
    def takeoff_acceleration(self) -> float:
        """Torso acceleration of the takeoff cubic, v1² / (2 (H1 − H0)) [m/s²].

        With t01 of Eq. 8 the cubic's a vanishes, so this is constant over the takeoff.
        """
        return self.liftoff_speed**2 / (2.0 * (self.liftoff_height - self.stand_height))


@dataclass(frozen=True)
class JumpSample:
    """The jump reference at one instant.

    torso_*: torso CoM height above the ground [m], [m/s], [m/s²].
    wheel_*: wheel bottom relative to the torso CoM, natural frame [m], [m/s].
    """

    phase: Phase
    phase_elapsed: float  # [s]; 0 before the takeoff (the plan knows no earlier stance)
    torso_height: float
    torso_velocity: float
    torso_acceleration: float
    wheel_x: float
    wheel_z: float
    wheel_vx: float
    wheel_vz: float

    @property
    def wheel_bottom_height(self) -> float:
        """Absolute height of the wheel's lowest point above the ground [m]."""
        return self.torso_height + self.wheel_z


@dataclass(frozen=True)
class BufferShape:
    """The buffer p3 -> p4 as two Eq. 9 cubics joined at the torso's lowest point p3'.

    Compression (H0, -v3) -> (H0 - dip, 0) over t_c, extension (H0 - dip, 0) -> (H0, 0)
    over t_e. The Eq. 9 cubic from (y0, v0) to (y1, 0) over T has
    y''(0) = (6 (y1 - y0) - 4 v0 T) / T^2 and y''(T) = (6 (y0 - y1) + 2 v0 T) / T^2; for
    the compression (y0 - y1 = dip, v0 = -v3):

        y''(0) = (4 v3 t_c - 6 dip) / t_c^2,   y''(t_c) = (6 dip - 2 v3 t_c) / t_c^2

    and for the rest-to-rest extension y''(0) = 6 dip / t_e^2 = -y''(t_e). z'' is linear
    in each cubic, so its lowest value in the buffer is the extension's end, -6 dip/t_e^2.
    Given the deceleration allowed at the end, a_end (the grip limit, see
    wheelleg_planner.validation.grip_acceleration_limit):

        t_e = sqrt(6 dip / a_end)                            (z''(p4) = -a_end)
        t_c = (sqrt(v3^2 + 6 a_end dip) - v3) / a_end        (z'' continuous at p3': the
                                                              compression ends at +a_end)

    t_c is the positive root of a_end t^2 + 2 v3 t - 6 dip = 0. The touchdown deceleration
    is then z''(p3) = 2 v3 / t_c - a_end (the mean of the linear z'' is v3 / t_c). The
    compression is monotone (z' rises from -v3 to 0 with z'' linear and z''(t_c) > 0), so
    the lowest torso height is exactly H0 - dip. The paper (one cubic (H0, -v3) -> (H0, 0))
    ends with z'' = -2 v3 / T: for 0.45 m and T = 0.4 s, -14.1 m/s^2, more than gravity
    (the legs would pull the wheels off the ground).
    """

    dip: float  # [m], H0 minus the lowest torso height
    end_deceleration: float  # a_end [m/s^2] > 0
    compression_time: float  # t_c [s]
    extension_time: float  # t_e [s]

    @classmethod
    def for_touchdown(cls, touchdown_speed: float, dip: float, end_deceleration: float
                      ) -> BufferShape:
        """The shape for v3 = ``touchdown_speed`` [m/s] (ValueError unless all are > 0)."""
        v3, a = touchdown_speed, end_deceleration
        if not (v3 > 0.0 and dip > 0.0 and a > 0.0):
            raise ValueError(f"buffer needs v3 > 0, dip > 0, end deceleration > 0: {v3}, "
                             f"{dip}, {a}")
        return cls(dip, a, (math.sqrt(v3 * v3 + 6.0 * a * dip) - v3) / a,
                   math.sqrt(6.0 * dip / a))

    @property
    def duration(self) -> float:
        """p3 -> p4, t_c + t_e [s]."""
        return self.compression_time + self.extension_time


@dataclass(frozen=True)
class JumpPlan:
    """One jump from the takeoff start t_start [s]: takeoff, flight, buffer.

    Segments (Eq. 9 cubics unless stated):
      takeoff  torso (H0, 0) → (H1, v1) over t01; wheel = −torso (on the ground)
      flight   torso ballistic H1 + v1 τ − g τ²/2 (with legs of mass: torso + kappa wheel
               ballistic, see JumpKeyPoints.from_heights); wheel (−H1, −v1) → (−H_s, 0)
               over t12 (retract), then (−H_s, 0) → (−H0, 0) over t23 (extend)
      buffer   torso (H0, −v3) → (H0 − dip, 0) over t_c (compression), then
               (H0 − dip, 0) → (H0, 0) over t_e (extension), see BufferShape; wheel = −torso
    Before t_start and after the buffer the reference is the stance at H0.
    """

    keys: JumpKeyPoints
    buffer_shape: BufferShape
    t_start: float  # takeoff start p0 [s]
    wheel_x: float  # wheel bottom x relative to the torso CoM [m]

    @classmethod
    def create(
        cls,
        H0: float,
        H1: float,
        H_s: float,
        H_pt: float,
        g: float,
        buffer_dip: float,
        buffer_end_deceleration: float,
        t_start: float,
        wheel_x: float,
        leg_factor: float = 0.0,
    ) -> JumpPlan:
        """The plan for a wheel clearance H_pt [m] starting at t_start [s]; the buffer dips
        the torso by ``buffer_dip`` [m] and ends decelerating at ``buffer_end_deceleration``
        [m/s^2] (see BufferShape; ``leg_factor``: see :meth:`JumpKeyPoints.from_heights`)."""
        keys = JumpKeyPoints.from_heights(H0, H1, H_s, H_pt, g, leg_factor)
        shape = BufferShape.for_touchdown(keys.touchdown_speed, buffer_dip,
                                          buffer_end_deceleration)
        return cls(keys, shape, t_start, wheel_x)

    @property
    def buffer_duration(self) -> float:
        """p3 -> p4 [s]."""
        return self.buffer_shape.duration

    @property
    def takeoff(self) -> CubicSegment:
        k = self.keys
        return CubicSegment(
            k.stand_height, 0.0, k.liftoff_height, k.liftoff_speed, k.takeoff_duration
        )

    @property
    def retract(self) -> CubicSegment:
        k = self.keys
        return CubicSegment(
            -k.liftoff_height, -k.liftoff_speed, -k.retracted_height, 0.0, k.rise_duration
        )

    @property
    def extend(self) -> CubicSegment:
        k = self.keys
        return CubicSegment(-k.retracted_height, 0.0, -k.stand_height, 0.0, k.fall_duration)

    @property
    def compression(self) -> CubicSegment:
        """Buffer, first part: touchdown (H0, −v3) to the lowest point (H0 − dip, 0)."""
        k, shape = self.keys, self.buffer_shape
        return CubicSegment(k.stand_height, -k.touchdown_speed, k.stand_height - shape.dip,
                            0.0, shape.compression_time)

    @property
    def extension(self) -> CubicSegment:
        """Buffer, second part: the lowest point back to (H0, 0)."""
        k, shape = self.keys, self.buffer_shape
        return CubicSegment(k.stand_height - shape.dip, 0.0, k.stand_height, 0.0,
                            shape.extension_time)

    def ground_segments(self) -> tuple[tuple[str, float, CubicSegment], ...]:
        """(name, start time [s], torso height cubic) of each phase with the wheels on the
        ground: takeoff, buffer compression, buffer extension (stance is constant)."""
        return (("takeoff", self.t_start, self.takeoff),
                ("buffer compression", self.touchdown_time, self.compression),
                ("buffer extension", self.bottom_time, self.extension))

    @property
    def liftoff_time(self) -> float:
        """p1 [s]."""
        return self.t_start + self.keys.takeoff_duration

    @property
    def apex_time(self) -> float:
        """p2 [s]: torso at H2, wheel bottom at H_pt."""
        return self.liftoff_time + self.keys.rise_duration

    @property
    def touchdown_time(self) -> float:
        """p3 [s]."""
        return self.apex_time + self.keys.fall_duration

    @property
    def bottom_time(self) -> float:
        """p3' [s]: the buffer's lowest torso height."""
        return self.touchdown_time + self.buffer_shape.compression_time

    @property
    def end_time(self) -> float:
        """p4 [s]: back to stance."""
        return self.touchdown_time + self.buffer_duration

    def phase_at(self, t: float) -> Phase:
        """The phase at t [s]; each phase includes its start and excludes its end."""
        if t < self.t_start or t >= self.end_time:
            return Phase.STANCE
        if t < self.liftoff_time:
            return Phase.TAKEOFF
        if t < self.touchdown_time:
            return Phase.FLIGHT
        return Phase.BUFFER

    def sample(self, t: float) -> JumpSample:
        """The reference at t [s]."""
        k = self.keys
        phase = self.phase_at(t)
        if phase is Phase.TAKEOFF:
            elapsed = t - self.t_start
            z, dz, ddz = self.takeoff.sample(elapsed)
            return self._grounded(phase, elapsed, z, dz, ddz)
        if phase is Phase.FLIGHT:
            elapsed = t - self.liftoff_time
            if elapsed < k.rise_duration:
                wz, wdz, wddz = self.retract.sample(elapsed)
            else:
                wz, wdz, wddz = self.extend.sample(elapsed - k.rise_duration)
            # z_hat = z + kappa wz is ballistic (kappa = 0: the torso itself, Eq. 8)
            kappa = k.leg_factor
            rise = k.liftoff_speed * (1.0 - kappa)
            z_hat = k.liftoff_height * (1.0 - kappa) + rise * elapsed - 0.5 * k.gravity * elapsed**2
            z = z_hat - kappa * wz
            dz = rise - k.gravity * elapsed - kappa * wdz
            ddz = -k.gravity - kappa * wddz
            return JumpSample(phase, elapsed, z, dz, ddz, self.wheel_x, wz, 0.0, wdz)
        if phase is Phase.BUFFER:
            elapsed = t - self.touchdown_time
            if t < self.bottom_time:
                z, dz, ddz = self.compression.sample(elapsed)
            else:
                z, dz, ddz = self.extension.sample(t - self.bottom_time)
            return self._grounded(phase, elapsed, z, dz, ddz)
        elapsed = t - self.end_time if t >= self.end_time else 0.0
        return self._grounded(phase, elapsed, k.stand_height, 0.0, 0.0)

    def flight_wheel(self, tau) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(wheel_z [m], its rate [m/s], its acceleration [m/s²]) relative to the torso at
        τ [s] from liftoff (an array within [0, t12 + t23]): the retract cubic, then the
        extend cubic; vectorized :meth:`sample`."""
        tau = np.asarray(tau, dtype=float)
        rise = self.keys.rise_duration
        (a1, b1, c1, d1), (a2, b2, c2, d2) = self.retract.coefficients, self.extend.coefficients
        t2 = np.clip(tau - rise, 0.0, self.keys.fall_duration)
        t1 = np.clip(tau, 0.0, rise)
        first = tau < rise
        z = np.where(first, ((a1 * t1 + b1) * t1 + c1) * t1 + d1, ((a2 * t2 + b2) * t2 + c2) * t2 + d2)
        vz = np.where(first, (3 * a1 * t1 + 2 * b1) * t1 + c1, (3 * a2 * t2 + 2 * b2) * t2 + c2)
        az = np.where(first, 6 * a1 * t1 + 2 * b1, 6 * a2 * t2 + 2 * b2)
        return z, vz, az

    def flight_wheel_bottom(self, tau) -> np.ndarray:
        """Height [m] of the wheel's lowest point above the ground at τ [s] from liftoff
        (array): torso (z_hat − kappa w_z, z_hat ballistic) + w_z; vectorized :meth:`sample`."""
        tau = np.asarray(tau, dtype=float)
        k = self.keys
        kappa = k.leg_factor
        wz = self.flight_wheel(tau)[0]
        z_hat = (k.liftoff_height * (1.0 - kappa) + k.liftoff_speed * (1.0 - kappa) * tau
                 - 0.5 * k.gravity * tau * tau)
        return z_hat + (1.0 - kappa) * wz

    def boundaries(self) -> tuple[float, float, float, float]:
        """Start times [s] of takeoff, flight, buffer and the stance after the jump."""
        return self.t_start, self.liftoff_time, self.touchdown_time, self.end_time

    def torso_height_pieces(self) -> PiecewiseCubic:
        """The torso height reference from t_start on as one piecewise cubic [m]: the
        takeoff cubic, the ballistic flight (two cubics: z = z_hat - kappa w_z with
        z_hat quadratic, split at the apex where w_z changes cubic), the buffer's two
        cubics, then H0 for ever."""
        k = self.keys
        kappa, g = k.leg_factor, k.gravity
        rise_speed = k.liftoff_speed * (1.0 - kappa)
        z_hat0 = k.liftoff_height * (1.0 - kappa)
        r = k.rise_duration
        z_hat_apex = z_hat0 + rise_speed * r - 0.5 * g * r * r
        flight = []
        for (a, b, c, d), (y0, v0) in ((self.retract.coefficients, (z_hat0, rise_speed)),
                                       (self.extend.coefficients,
                                        (z_hat_apex, rise_speed - g * r))):
            flight.append((y0 - kappa * d, v0 - kappa * c, -0.5 * g - kappa * b, -kappa * a))
        coefficients = (_lowest_first(self.takeoff) + flight[0] + flight[1]
                        + _lowest_first(self.compression) + _lowest_first(self.extension)
                        + (k.stand_height, 0.0, 0.0, 0.0))
        return PiecewiseCubic(self._knots(), coefficients)

    def _knots(self) -> tuple[float, ...]:
        """p0, p1, p2, p3, p3', p4 [s]."""
        return (self.t_start, self.liftoff_time, self.apex_time, self.touchdown_time,
                self.bottom_time, self.end_time)

    def wheel_z_pieces(self) -> PiecewiseCubic:
        """The wheel reference relative to the torso from t_start on [m]: minus the torso
        height on the ground, the retract and extend cubics in flight, then -H0."""
        def negated(segment: CubicSegment) -> tuple[float, ...]:
            return tuple(-c for c in _lowest_first(segment))

        coefficients = (negated(self.takeoff) + _lowest_first(self.retract)
                        + _lowest_first(self.extend) + negated(self.compression)
                        + negated(self.extension) + (-self.keys.stand_height, 0.0, 0.0, 0.0))
        return PiecewiseCubic(self._knots(), coefficients)

    def _grounded(
        self, phase: Phase, elapsed: float, z: float, dz: float, ddz: float
    ) -> JumpSample:
        """A sample with the wheel on the ground: wheel = −torso height."""
        return JumpSample(phase, elapsed, z, dz, ddz, self.wheel_x, -z, 0.0, -dz)


def _lowest_first(segment: CubicSegment) -> tuple[float, float, float, float]:
    """Eq. 9's (a, b, c, d) of ``segment`` as (c0, c1, c2, c3) = (d, c, b, a)."""
    a, b, c, d = segment.coefficients
    return d, c, b, a
