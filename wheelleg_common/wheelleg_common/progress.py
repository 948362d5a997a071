"""One updating progress line for long commands (no rclpy, no dependency).

On a terminal the line is redrawn in place (carriage return, then the ANSI "erase to end of
line", ``ESC [K``) at most every ``min_interval`` seconds of wall time, and erased by
:meth:`Progress.close` so that the command's own output starts on a clean line. When the
stream is not a terminal (a log file, a pipe, a test) nothing is written, unless
``every`` is given: then a plain line at most every ``every`` seconds (for batch logs).

    with Progress("rendering", total=270, unit="frames") as bar:
        for k in range(270):
            ...
            bar.update(k + 1, "t = 3.20 s")
"""

from __future__ import annotations

import sys
import time
from typing import Callable, TextIO

CLEAR = "\r\x1b[K"  # back to the line's start, erase it
BAR_WIDTH = 24  # characters of the bar [-]


def is_terminal(stream: TextIO) -> bool:
    """``stream`` is an interactive terminal (a TTY); False for files, pipes, closed streams."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def format_duration(seconds: float) -> str:
    """``75.2`` -> ``1:15``; ``3725`` -> ``1:02:05`` (wall-time display, whole seconds)."""
    seconds = max(0, int(round(seconds)))
    hours, rest = divmod(seconds, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


class Progress:
    """A progress line on ``stream`` (default stdout) for ``total`` steps (None: unknown,
    no bar or ETA). ``update(done, text)`` sets the steps done and a free text; the line
    reads ``label [#####.....] 45 % 123/270 frames, 9.8 frames/s, ETA 0:15  text``."""

    def __init__(self, label: str, total: float | None = None, unit: str = "",
                 stream: TextIO | None = None, min_interval: float = 0.1,
                 every: float | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.label = label
        self.total = total
        self.unit = unit
        self.stream = stream if stream is not None else sys.stdout
        self.tty = is_terminal(self.stream)
        self.min_interval = min_interval  # between redraws on a terminal [s wall]
        self.every = every  # between plain lines when not a terminal [s wall]; None: silent
        self._clock = clock
        self._start = clock()
        self._last_draw = -float("inf")
        self._drawn = False  # a line is on the terminal (to erase)
        self.done = 0.0
        self.text = ""

    @property
    def enabled(self) -> bool:
        """Anything will be written (a terminal, or ``every`` given)."""
        return self.tty or self.every is not None

    def line(self) -> str:
        """The line as it would be drawn now."""
        elapsed = self._clock() - self._start
        parts = [self.label]
        unit = f" {self.unit}" if self.unit else ""
        if self.total:
            share = min(max(self.done / self.total, 0.0), 1.0)
            filled = int(round(share * BAR_WIDTH))
            parts.append(f"[{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {100 * share:3.0f} %")
            parts.append(f"{self.done:g}/{self.total:g}{unit}")
        elif self.done:
            parts.append(f"{self.done:g}{unit}")
        if elapsed > 0 and self.done > 0:
            rate = self.done / elapsed
            stats = f"{rate:.1f}{unit or ' steps'}/s"
            if self.total and self.done < self.total:
                stats += f", ETA {format_duration((self.total - self.done) / rate)}"
            parts.append(stats)
        if self.text:
            parts.append(self.text)
        return "  ".join(parts)

    def update(self, done: float | None = None, text: str | None = None,
               force: bool = False) -> None:
        """Record progress (``done`` steps, ``text``) and redraw if it is time to."""
        if done is not None:
            self.done = done
        if text is not None:
            self.text = text
        if not self.enabled:
            return
        now = self._clock()
        interval = self.min_interval if self.tty else self.every
        if not force and now - self._last_draw < interval:
            return
        self._last_draw = now
        if self.tty:
            self.stream.write(CLEAR + self.line())
            self._drawn = True
        else:
            self.stream.write(self.line() + "\n")
        self.stream.flush()

    def clear(self) -> None:
        """Erase the line from the terminal (before other output); drawn again on update."""
        if self.tty and self._drawn:
            self.stream.write(CLEAR)
            self.stream.flush()
            self._drawn = False

    def echo(self, text: str, file: TextIO | None = None) -> None:
        """Print ``text`` as a line of the command's own output (to ``file``, default the
        progress stream): the progress line is erased first and drawn again below it."""
        drawn = self._drawn
        self.clear()
        print(text, file=file if file is not None else self.stream, flush=True)
        if drawn:
            self.update(force=True)

    def close(self) -> None:
        """Erase the line (terminal); the command's own summary follows on a clean line."""
        self.clear()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


PHASES = {0: "stance", 1: "takeoff", 2: "flight", 3: "buffer"}  # BodyReference.PHASE_*


class RealTimeFactor:
    """Achieved real-time factor [-] over the last ``window`` seconds of wall time: the
    sim time [s] gained over the wall time [s] between the oldest and newest sample."""

    def __init__(self, window: float = 2.0) -> None:
        self.window = window
        self._samples: list[tuple[float, float]] = []  # (wall, sim) [s]

    def add(self, wall: float, sim: float) -> None:
        if self._samples and sim < self._samples[-1][1]:  # a new timeline: start again
            self._samples.clear()
        self._samples.append((wall, sim))
        while len(self._samples) > 2 and wall - self._samples[1][0] >= self.window:
            self._samples.pop(0)

    @property
    def value(self) -> float | None:
        """None until two samples are at least 0.2 s of wall time apart."""
        if len(self._samples) < 2:
            return None
        (w0, s0), (w1, s1) = self._samples[0], self._samples[-1]
        return (s1 - s0) / (w1 - w0) if w1 - w0 >= 0.2 else None


def run_line(sim_time: float | None, duration: float, rtf: float | None,
             phase: int | None, speed: float | None) -> str:
    """The status text of a running graph: ``sim 3.42 / 9.00 s  RTF 1.08  flight
    1.94 m/s``; ``duration`` 0: no end (an idle graph); None values as ``-``."""
    if sim_time is None:
        return "waiting for the controller's first wbc/status"
    total = f" / {duration:.2f}" if duration > 0 else ""
    parts = [f"sim {sim_time:6.2f}{total} s",
             f"RTF {rtf:.2f}" if rtf is not None else "RTF -",
             f"phase {PHASES.get(phase, str(phase)) if phase is not None else '-'}",
             f"speed {speed:5.2f} m/s" if speed is not None else "speed -"]
    return "  ".join(parts)
