"""wheelleg_common.progress: one line redrawn in place on a terminal and erased at the end,
nothing (or a plain line every N s) when the output is a file or a pipe; the run line of
start.sh and its achieved real-time factor."""

from __future__ import annotations

import io
import os

from wheelleg_common.progress import CLEAR, Progress, RealTimeFactor, format_duration, run_line


class Tty(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


class Clock:
    """A wall clock the test moves [s]."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_terminal_redraws_one_line_and_erases_it():
    """On a terminal each update (at most every min_interval) rewrites the same line
    (carriage return + erase, no newline) with the bar, count, rate and ETA; close
    erases it, so that what follows starts on a clean line."""
    out, clock = Tty(), Clock()
    bar = Progress("rendering", total=10, unit="frames", stream=out, min_interval=0.1,
                   clock=clock)
    clock.now = 1.0
    bar.update(2, "t = 0.07 s")
    bar.update(3)  # within min_interval: not drawn
    clock.now = 2.0
    bar.update(4)
    bar.close()
    text = out.getvalue()
    assert "\n" not in text
    draws = text.split(CLEAR)
    assert draws[0] == "" and draws[-1] == "" and len(draws) == 4  # 2 draws + the erase
    assert draws[1] == ("rendering  [#####...................]  20 %  2/10 frames  "
                        "2.0 frames/s, ETA 0:04  t = 0.07 s")
    assert draws[2].startswith("rendering  [##########..............]  40 %  4/10 frames")


def test_real_terminal_is_detected(tmp_path):
    """A pseudo-terminal counts as a terminal, a file does not (nothing written to it)."""
    master, slave = os.openpty()
    try:
        with os.fdopen(slave, "w", closefd=False) as tty:
            assert Progress("x", stream=tty).tty
    finally:
        os.close(master)
        os.close(slave)
    with open(tmp_path / "log.txt", "w") as log:
        bar = Progress("x", total=3, stream=log)
        bar.update(1, force=True)
        bar.close()
        assert not bar.tty and not bar.enabled
    assert (tmp_path / "log.txt").read_text() == ""


def test_not_a_terminal_plain_lines_only_when_asked():
    """Not a terminal: silent by default; with ``every`` one plain line (newline, no
    control characters) at most every ``every`` seconds, and nothing to erase."""
    silent = io.StringIO()
    Progress("x", total=5, stream=silent).update(5, force=True)
    assert silent.getvalue() == ""
    out, clock = io.StringIO(), Clock()
    bar = Progress("battery", total=4, unit="cases", stream=out, every=10.0, clock=clock)
    for k in range(1, 5):
        clock.now = 4.0 * k
        bar.update(k)
    bar.close()
    lines = out.getvalue().splitlines()
    assert len(lines) == 2 and "\r" not in out.getvalue() and "\x1b" not in out.getvalue()
    assert lines[0].startswith("battery  [######")  # at 4 s (1/4), then at 16 s (4/4)
    assert "4/4 cases" in lines[1]


def test_run_line_and_real_time_factor():
    """The start.sh line: sim time / duration, RTF, phase name, speed; no duration when
    idle; the RTF is sim over wall time over the window and restarts on a clock that
    goes back."""
    assert run_line(3.4213, 9.0, 1.078, 2, 1.944) == (
        "sim   3.42 / 9.00 s  RTF 1.08  phase flight  speed  1.94 m/s")
    assert run_line(12.0, 0.0, None, 0, 0.0) == "sim  12.00 s  RTF -  phase stance  speed  0.00 m/s"
    assert run_line(None, 9.0, None, None, None).startswith("waiting")
    rtf = RealTimeFactor(window=2.0)
    assert rtf.value is None
    for k in range(50):  # 0.1 s of wall time per 0.05 s of sim time: RTF 0.5
        rtf.add(0.1 * k, 0.05 * k)
    assert abs(rtf.value - 0.5) < 1e-9
    rtf.add(5.0, 0.0)  # a new timeline
    assert rtf.value is None
    assert format_duration(75.2) == "1:15" and format_duration(3725) == "1:02:05"
