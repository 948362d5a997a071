"""Scaled copies of the robot (lengths x s, masses x s^3, inertias x s^5,
efforts x s^4) stand, drive and jump the default scenario in the in-process loop with
no per-robot config: every size-dependent value derived from their URDF. Judged from
ground truth (metrics.py, the fall relative to the robot). Each run is played once per
module (~1-3 s of wall time each)."""

from __future__ import annotations

import math

import pytest

from wheelleg_common.scenario import Scenario
from wheelleg_eval.scaled_run import run_robot


_cache: dict[tuple, dict] = {}


def figures(s: float, scenario: Scenario | None = None, **options) -> dict:
    """The figures of robot ``s`` on ``scenario`` (default: config/scenario.yaml)."""
    key = (s, scenario, tuple(sorted(options.items())))
    if key not in _cache:
        import tempfile
        from pathlib import Path

        with tempfile.TemporaryDirectory() as folder:
            result = run_robot(s, Path(folder), scenario=scenario, **options)
        print(result.text())
        _cache[key] = result.figures
    return _cache[key]


@pytest.mark.parametrize("s", [0.5, 0.7, 1.3])
def test_scaled_robot_runs_the_default_scenario(s):
    """The paper scenario (0 -> 2 m/s, jumps of H_pt 0.45 m at 3.35 and 5.85 s) unchanged:
    no fall; the speed tracked (ramp error < 0.1 m/s, cruising < 0.03 m/s); each jump it
    cannot fly rejected with the reason (0.45 m is above the 0.5x / 0.7x robots' range:
    measured 0.2575 / 0.3605 m), the others clear >= 95 % of the 0.45 m asked (1.3x:
    measured 0.467 m twice); peak torques within the URDF's limits, leg force below
    f_z_max. Measured: 0.5x ramp 0.034, cruising 0.005 m/s; 1.3x 0.055 / 0.008 m/s."""
    f = figures(s)
    assert not f["fell"], f"fell at {f['fall_time']}"
    assert f["speed_error_ramp"] < 0.1 and f["speed_error_stance"] < 0.03
    assert len(f["jumps"]) == 2
    for jump in f["jumps"]:
        if jump["accepted"]:
            assert jump["ratio"] >= 0.95, jump
        else:
            assert "max_jump_height" in jump["reason"] and jump["asked"] > f["max_jump_height"]
    assert any(j["accepted"] for j in f["jumps"]) == (f["max_jump_height"] >= 0.45)
    for joint in ("hip", "knee", "wheel"):
        assert f["peak_torques"][joint] <= f["torque_limits"][joint] + 1e-6
    assert f["peak_leg_fz"] < f["f_z_max"]


def test_small_robot_flies_a_jump_within_its_range():
    """0.7x robot, 0 -> 2 m/s and a jump of H_pt 0.30 m (0.43 L, within its 0.175-0.3605 m):
    accepted, cleared to >= 95 %, no fall, flight pitch within 0.15 rad (measured: see the
    printed figures)."""
    f = figures(0.7, Scenario(5.5, (0.0,), (2.0,), (3.35,), (0.30,)))
    assert not f["fell"]
    (jump,) = f["jumps"]
    assert jump["accepted"] and jump["ratio"] >= 0.95, jump
    assert max(abs(p) for p in jump["pitch"]) < 0.15 and math.isfinite(jump["clearance"])


def test_a_robot_with_smaller_wheels_drives_and_jumps_from_its_urdf_file(tmp_path):
    """Not a scaled copy: the default robot with 0.10 m wheels instead of 0.15 m (the
    collision sphere and the visual cylinder edited in the URDF text), run from its file
    (run_urdf, as `scripts/scaled_robots.py FILE`). Its stand height follows the wheel
    (H0 0.80 m, was 0.85); 0 -> 2 m/s and one 0.45 m jump: no fall, cleared to >= 95 %
    (measured 0.460 m, flight pitch (-0.030, 0.069) rad on the full default scenario)."""
    from wheelleg_eval.scaled_run import run_urdf
    from wheelleg_description.files import urdf_path

    text = urdf_path().read_text()
    assert text.count('radius="0.15"') == 4  # 2 wheels x (visual cylinder, collision sphere)
    path = tmp_path / "small_wheels.urdf"
    path.write_text(text.replace('radius="0.15"', 'radius="0.10"'))
    f = run_urdf(path, Scenario(5.5, (0.0,), (2.0,), (3.35,), (0.45,))).figures
    assert abs(f["stand_height"] - 0.80) < 1e-9, f["stand_height"]
    assert not f["fell"]
    (jump,) = f["jumps"]
    assert jump["accepted"] and jump["ratio"] >= 0.95, jump


def test_scaled_robots_script_refuses_a_urdf_it_cannot_control(tmp_path):
    """`scripts/scaled_robots.py FILE` checks the file as robot_check does: a URDF without
    the right knee joint exits 2 with the reason, and runs nothing."""
    import subprocess
    import sys

    from wheelleg_testing.support import REPO
    from wheelleg_description.files import urdf_path

    path = tmp_path / "no_knee.urdf"
    path.write_text(urdf_path().read_text().replace('name="right_knee"', 'name="right_elbow"'))
    done = subprocess.run([sys.executable, str(REPO / "scripts" / "scaled_robots.py"), str(path)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done
    assert "refused" in done.stderr and "right_knee" in done.stderr, done.stderr
