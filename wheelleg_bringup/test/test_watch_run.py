"""Watching a run, on one short real run of the default graph over DDS:
``scripts/start.sh --duration 3`` on a pseudo-terminal (its own ROS_DOMAIN_ID, logs and
bag in the test's folder). Also, without a run: the Foxglove layout's structure, and
the progress node writing nothing when its output is not a terminal."""

from __future__ import annotations

import io
import json
import os
import re
import select
import subprocess
import time
from pathlib import Path

import pytest

from wheelleg_eval.bag_cli import main as bag_main
from wheelleg_bag.reader import Bag
from wheelleg_testing.support import REPO

START = REPO / "scripts" / "start.sh"
LAYOUT = REPO / "docs" / "foxglove_layout.json"
DURATION = 6.0  # [s of sim time]: long enough for the progress node (nice 19) to match and
#                 draw on a loaded machine: the composed graph runs 3 s in ~2.4 s of wall time
CLEAR = "\r\x1b[K"


def _run_on_a_terminal(tmp_path: Path, domain: int) -> tuple[int, str, Path, Path]:
    """start.sh with stdout and stderr on a pty; (exit status, output, run dir, bag dir)."""
    master, slave = os.openpty()
    runs, bags = tmp_path / "out", tmp_path / "bags"
    env = dict(os.environ, WHEELLEG_RUNS_DIR=str(runs), WHEELLEG_BAGS_DIR=str(bags))
    proc = subprocess.Popen(["bash", str(START), "--domain-id", str(domain), "--duration",
                             str(DURATION)], stdin=subprocess.DEVNULL, stdout=slave,
                            stderr=slave, env=env, cwd=REPO, start_new_session=True)
    os.close(slave)
    chunks, deadline = [], time.monotonic() + 120.0
    try:
        while time.monotonic() < deadline:
            ready, _, _ = select.select([master], [], [], 0.5)
            if ready:
                try:
                    chunk = os.read(master, 65536)
                except OSError:  # the pty closed: every writer has gone
                    break
                if not chunk:
                    break
                chunks.append(chunk)
            elif proc.poll() is not None:
                break
        status = proc.wait(timeout=30)
    finally:
        os.close(master)
        if proc.poll() is None:
            proc.kill()
    text = b"".join(chunks).decode(errors="replace")
    return status, text, next(runs.iterdir()), next(bags.iterdir())


def _field(message, path: str):
    """The value at a Foxglove message path's field part (``.a.b[2]``) of ``message``."""
    value = message
    for name, index in re.findall(r"\.(\w+)(?:\[(\d+)\])?", path):
        value = getattr(value, name)
        if index:
            value = value[int(index)]
    return value


def _layout() -> dict:
    return json.loads(LAYOUT.read_text())


def test_layout_structure():
    """docs/foxglove_layout.json parses as a Foxglove app layout: configById keyed
    ``<Panel>!<id>``, a split tree naming exactly those panels, a 3D panel with the URDF
    layer from /robot_description driven by /tf, and plot series of ``/topic.field``."""
    doc = _layout()
    assert set(doc) >= {"configById", "layout", "globalVariables", "playbackConfig"}
    configs = doc["configById"]
    assert all(re.fullmatch(r"[A-Za-z0-9]+![\w-]+", key) for key in configs)

    def leaves(node) -> list[str]:
        if isinstance(node, str):
            return [node]
        assert node["direction"] in ("row", "column") and 0 < node["splitPercentage"] < 100
        return leaves(node["first"]) + leaves(node["second"])

    assert sorted(leaves(doc["layout"])) == sorted(configs)
    urdf = configs["3D!wheelleg"]["layers"]["urdf"]
    assert (urdf["layerId"], urdf["sourceType"], urdf["topic"], urdf["controlMode"]) == (
        "foxglove.Urdf", "topic", "/robot_description", "transforms")
    plots = [c for key, c in configs.items() if key.startswith("Plot!")]
    assert len(plots) == 5
    for plot in plots:
        assert plot["paths"] and all(re.fullmatch(r"/[\w/]+(\.\w+(\[\d+\])?)+", p["value"])
                                     for p in plot["paths"])


def test_progress_node_writes_nothing_off_a_terminal(monkeypatch):
    """The progress node (python -m wheelleg_bringup.run_progress) exits at once, silent,
    when its stdout is not a terminal (a log file, a pipe): no ROS node is made."""
    from wheelleg_bringup import run_progress

    out = io.StringIO()
    monkeypatch.setattr("sys.stdout", out)
    assert run_progress.main(["--duration", "9"]) == 0
    assert out.getvalue() == ""


@pytest.mark.slow
@pytest.mark.dds
def test_default_run_on_a_terminal_progress_layout_topics_and_video(ros_domain, tmp_path):
    """One 3 s run of the default graph on a pseudo-terminal:
    - start.sh draws the progress line (sim time / duration, RTF, phase, speed), redrawn in
      place, and erases it before its closing lines (deadline summary, metrics table);
    - no log file of the run holds a progress line;
    - every topic the Foxglove layout names is in the run's bag, and every plot path is a
      numeric field of that topic's messages;
    - ``bag video`` of the bag makes one frame per 1/30 s of sim time (3 s: 90), which
      imageio reads back at the asked size."""
    status, output, run_dir, bag_dir = _run_on_a_terminal(tmp_path, ros_domain)
    assert status == 0, output[-3000:]
    draws = re.findall(r"\r\x1b\[K(\[start\]  sim [^\r\n]*)", output)
    assert draws, f"no progress line on the terminal:\n{output[-3000:]}"
    assert re.fullmatch(rf"\[start\]  sim +\d+\.\d\d / {DURATION:.2f} s  RTF (\d+\.\d\d|-)  phase "
                        r"(stance|takeoff|flight|buffer)  speed +-?\d+\.\d\d m/s", draws[-1])
    closing = output.index("[start] simulator deadline summary")
    assert output.rfind(CLEAR) < closing, "a progress line after the closing output"
    assert output[output.rfind(CLEAR) + len(CLEAR):closing].count("[start]  sim") == 0
    for log in run_dir.rglob("*.log"):
        text = log.read_text(errors="replace")
        assert "\x1b[K" not in text and "[start]  sim" not in text, f"progress line in {log}"

    layout = _layout()
    with Bag(bag_dir) as bag:
        topics = set(bag.topics)
        three_d = layout["configById"]["3D!wheelleg"]
        named = {three_d["layers"]["urdf"]["topic"], *three_d["topics"]}
        assert named <= topics, f"3D panel topics not in the bag: {named - topics}"
        for key, config in layout["configById"].items():
            for series in config.get("paths", []):
                topic, fields = re.match(r"(/[\w/]+?)(\..*)", series["value"]).groups()
                assert topic in topics, f"{key}: {topic} not in the bag"
                message = next(msg for _, _, msg in bag.decoded([topic]))
                value = _field(message, fields)
                assert isinstance(value, (int, float)), f"{key}: {series['value']} = {value!r}"

    import imageio.v2 as imageio

    out = tmp_path / "run.mp4"
    assert bag_main(["video", str(bag_dir), "--out", str(out), "--width", "192",
                     "--height", "108", "--renderer", "tiny"]) == 0
    reader = imageio.get_reader(str(out))
    frames = [frame for frame in reader]
    reader.close()
    assert len(frames) == int(DURATION * 30) and frames[0].shape == (108, 192, 3)
