"""Golden record of the whole-body controller: same inputs, same outputs (to 1e-9).

data/controller_golden.npz holds the first 4.6 s (2300 ticks at 500 Hz) of the paper's
scenario run in the in-process loop (stance, driving, the jump commanded at 3.35 s:
takeoff, flight, buffer, landing): per tick the controller's inputs (the Measurements
arrays and every BodyReferenceSample field) and its outputs as recorded when the file
was made. The test feeds these inputs, in order, to a fresh WholeBodyController (the
torques of a tick depend on the controller's state: filters, adaptive gain, QP warm
start, contact hysteresis, flight latches) and checks, on every tick:

* ``torques`` [N m], ``virtual_wrench`` (Eq. 12) and ``leg_wrenches`` (the QP's x, zero
  in flight) to 1e-9 absolute, and ``flight_pitch_moment`` [N m] to 1e-9;
* ``mode`` (the phase the controller ran), ``saturated`` and ``qp_failures`` exactly;
* of the estimate: ``height``, ``vertical_velocity``, ``forward_speed``,
  ``forward_acceleration``, ``pitch``, ``pitch_rate``, ``lean``, ``lean_rate``,
  ``com_height``, ``wheel_load`` (both sides) to 1e-9 and ``contact`` exactly.

It guards refactorings meant to change speed only. When the controller's behaviour is
changed on purpose, regenerate the record (and say so in the commit):

    .venv/bin/python wheelleg_eval/test/test_controller_golden.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).parent / "data" / "controller_golden.npz"
TICKS = 2300  # 4.6 s at 500 Hz: the first jump (commanded at 3.35 s) has landed
TOL = 1e-9

MEASUREMENT_ARRAYS = ("q", "dq", "tau", "orientation", "angular_velocity", "specific_force")
REFERENCE_FLOATS = (
    "phase_elapsed", "torso_height", "torso_vertical_velocity", "torso_vertical_acceleration",
    "forward_speed", "forward_acceleration", "roll", "pitch", "yaw_rate", "wheel_x", "wheel_z",
    "wheel_vx", "wheel_vz", "yaw_acceleration",
)
OUTPUT_ARRAYS = ("torques", "virtual_wrench", "leg_wrenches")
ESTIMATE_FLOATS = ("height", "vertical_velocity", "forward_speed", "forward_acceleration",
                   "pitch", "pitch_rate", "lean", "lean_rate", "com_height")


def _outputs(out) -> dict[str, np.ndarray]:
    """One tick's checked outputs as arrays (the record's columns)."""
    e = out.estimate
    row = {k: np.asarray(getattr(out, k), dtype=float) for k in OUTPUT_ARRAYS}
    row.update({f"est_{k}": np.float64(getattr(e, k)) for k in ESTIMATE_FLOATS})
    row["est_wheel_load"] = np.asarray(e.wheel_load, dtype=float)
    row["est_contact"] = np.asarray(e.contact, dtype=bool)
    row["mode"] = np.int8(int(out.mode))
    row["saturated"] = np.bool_(out.saturated)
    row["qp_failures"] = np.int32(out.qp_failures)
    row["flight_pitch_moment"] = np.float64(out.flight_pitch_moment)
    return row


def record(path: Path = DATA, ticks: int = TICKS) -> None:
    """Run the in-process loop for ``ticks`` and write its inputs and outputs to ``path``."""
    import dataclasses

    from wheelleg_eval.in_process_loop import (
        InProcessLoop, LoopConfig, load_scenario, measurements,
    )

    cfg = LoopConfig.from_files()
    loop = InProcessLoop(cfg)
    scenario = dataclasses.replace(load_scenario(), duration=ticks * loop.period_ns * 1e-9)
    columns: dict[str, list] = {}
    tick = [0]

    def keep(state, ref, out):
        m = measurements(state, tick[0] * loop.period_ns * 1e-9)
        tick[0] += 1
        row = {"time": np.float64(m.time), "ref_phase": np.int8(int(ref.phase))}
        row.update({k: np.asarray(getattr(m, k), dtype=float) for k in MEASUREMENT_ARRAYS})
        row.update({f"ref_{k}": np.float64(getattr(ref, k)) for k in REFERENCE_FLOATS})
        row.update(_outputs(out))
        for key, value in row.items():
            columns.setdefault(key, []).append(value)

    try:
        loop.run(scenario, on_tick=keep)
    finally:
        loop.close()
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **{k: np.asarray(v) for k, v in columns.items()})
    print(f"wrote {path} ({len(columns['time'])} ticks, {path.stat().st_size / 1e3:.0f} kB)")


def replay_inputs(data) -> list:
    """(Measurements, BodyReferenceSample) per tick from the record's columns."""
    from wheelleg_common.reference import BodyReferenceSample, Phase
    from wheelleg_control.estimator import Measurements

    inputs = []
    for i in range(len(data["time"])):
        m = Measurements(time=float(data["time"][i]),
                         **{k: data[k][i].copy() for k in MEASUREMENT_ARRAYS})
        ref = BodyReferenceSample(phase=Phase(int(data["ref_phase"][i])),
                                  **{k: float(data[f"ref_{k}"][i]) for k in REFERENCE_FLOATS})
        inputs.append((m, ref))
    return inputs


@pytest.fixture(scope="module")
def golden():
    with np.load(DATA) as data:
        return {k: data[k] for k in data.files}


def test_record_covers_a_whole_jump(golden):
    """The record runs stance, then takeoff, flight, buffer and back to stance."""
    from wheelleg_common.reference import Phase

    phases = [Phase(int(p)) for p in golden["ref_phase"]]
    order = [p for i, p in enumerate(phases) if i == 0 or p != phases[i - 1]]
    assert order[:1] == [Phase.STANCE]
    for phase in (Phase.TAKEOFF, Phase.FLIGHT, Phase.BUFFER):
        assert phase in order
    assert order[-1] == Phase.STANCE and len(order) >= 5
    assert np.any(golden["mode"] == int(Phase.FLIGHT))
    assert np.any(~golden["est_contact"].all(axis=1))  # the estimator saw the liftoff


def test_controller_reproduces_the_golden_record(golden, urdf):
    """Every tick's outputs equal the recorded ones (see the module docstring)."""
    from wheelleg_control.controller_parameters import load_controller_config
    from wheelleg_control.whole_body_controller import WholeBodyController
    from wheelleg_description.robot_model import RobotModel

    ctl = WholeBodyController(load_controller_config(), RobotModel.from_urdf(urdf))
    worst: dict[str, float] = {}
    for i, (m, ref) in enumerate(replay_inputs(golden)):
        row = _outputs(ctl.update(m, ref))
        for key, value in row.items():
            expected = golden[key][i]
            if value.dtype.kind == "f":
                diff = float(np.max(np.abs(value - expected)))
                worst[key] = max(worst.get(key, 0.0), diff)
                assert diff <= TOL, f"tick {i} (t = {m.time:.3f} s): {key} off by {diff:.3g}"
            else:
                assert np.array_equal(value, expected), f"tick {i} (t = {m.time:.3f} s): {key}"
    print("largest differences:", {k: f"{v:.2g}" for k, v in worst.items()})


if __name__ == "__main__":
    record()
