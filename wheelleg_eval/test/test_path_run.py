"""The path follower closes the loop on the odometry alone, in-process: the first side
and corner of the path scenario (config/path_follower.yaml), its box jumped."""

import pytest

from wheelleg_eval.path_run import run_path


@pytest.mark.slow
def test_the_follower_drives_the_first_side_jumps_the_box_and_takes_the_corner():
    """12 s of the path scenario: the jump over the box is accepted and flown without
    touching it, the robot stays up, and ground truth stays within 0.35 m of the path
    (in-process measured: max 0.22 m over the first 12 s) while it covers > 15 m."""
    result = run_path(duration=12.0)
    assert len(result.jumps) == 1 and "accepted" in result.jumps[0], result.jumps
    assert result.box_touches == 0
    assert not result.fell
    assert result.travelled > 15.0
    assert result.cross_track_max < 0.35, result.cross_track_max
