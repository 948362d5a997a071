"""Bags of several robots (one recording, robots in /robot1, /robot2): every bag tool
reads one robot's topics exactly (never another robot's), ``--ns`` selects, a tool that
needs one robot refuses a bag of several naming them, metrics score each robot apart,
and a bag of one robot is handled as before. No DDS (synthetic bags: robot_bags.py)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robot_bags import REF_SPEED, Robot, write_robots
from wheelleg_bag import robots
from wheelleg_eval import series
from wheelleg_eval.bag_cli import main as bag_main
from wheelleg_eval.metrics_report import bag_metrics
from wheelleg_eval.metrics_report import main as metrics_main
from wheelleg_bag.playback import select_for_robot
from wheelleg_bag.reader import Bag


ROBOT2 = Robot("/robot2", speed=0.7, height_offset=0.01, jump=0.35, fresh=390,
               dropped=tuple(range(100, 110)))


@pytest.fixture(scope="module")
def two(tmp_path_factory) -> Path:
    """robot1 tracks its reference exactly; robot2 drives 0.2 m/s too fast, stands 10 mm
    high, had a jump accepted, 10 safe periods and 10 joint_commands missing."""
    return write_robots(tmp_path_factory.mktemp("bags") / "two", [Robot("/robot1"), ROBOT2])


def test_namespace_names_and_exact_topics():
    """Namespaces normalize; robot namespaces are those with joint_states (natural
    order); a topic belongs to the longest robot namespace it lies under."""
    assert robots.normalize("robot2") == robots.normalize("/robot2/") == "/robot2"
    assert robots.normalize("") == "/"
    with pytest.raises(ValueError, match="not a ROS name"):
        robots.normalize("robot 2")
    assert robots.join("/robot2", "wbc/status") == "/robot2/wbc/status"
    assert robots.join("/", "wbc/status") == "/wbc/status"
    assert robots.join("/robot2", "/clock") == "/clock"
    names = ["/robot10/joint_states", "/robot2/joint_states", "/robot1/joint_states",
             "/robot1/wbc/status", "/clock", "/diagnostics", "/robot1x/joint_states"]
    assert robots.robot_namespaces(names) == ["/robot1", "/robot1x", "/robot2", "/robot10"]
    assert robots.robot_namespaces(["/a/wbc/status", "/clock"]) == ["/a"], "no joint_states"
    assert robots.robot_namespaces(["/clock"]) == []
    every = robots.robot_namespaces(names)
    assert robots.owner("/robot1x/joint_states", every) == "/robot1x"
    assert robots.scope_topics(names, "robot1") == ["/clock", "/robot1/joint_states",
                                                    "/robot1/wbc/status"]


def test_find_topic_never_picks_another_robots_topic(two: Path):
    """For robot2 every topic is /robot2/...; a name robot2 lacks (jump_status of robot1,
    here the other way round) is None, not robot1's; the root /diagnostics only on
    request. Without a namespace a bag of two robots is refused, naming both."""
    with Bag(two) as bag:
        assert series.find_topic(bag, "ground_truth/odom", "robot2") == "/robot2/ground_truth/odom"
        assert series.find_topic(bag, "jump_status", "robot2") == "/robot2/jump_status"
        assert series.find_topic(bag, "jump_status", "robot1") is None
        assert series.find_topic(bag, "diagnostics", "robot1") is None
        assert series.find_topic(bag, "diagnostics", "robot1", root_fallback=True) == "/diagnostics"
        with pytest.raises(robots.NamespaceError,
                           match="the bag holds robots /robot1, /robot2: choose one with --ns"):
            series.odometry(bag)
        with pytest.raises(robots.NamespaceError, match="no robot in namespace /robot3"):
            series.odometry(bag, "robot3")
        assert series.odometry(bag, "robot2")["forward_speed"] == pytest.approx(0.7)


def test_metrics_are_each_robots_own(two: Path):
    """robot1 and robot2 are scored from their own topics: speed error 0 / 0.2 m/s,
    height error 0 / 10 mm, the jump only robot2's, the simulator's deadline status the
    one named after each robot."""
    one, other = bag_metrics(two, "robot1"), bag_metrics(two, "/robot2")
    assert one.speed_error_stance == pytest.approx(0.0, abs=1e-9)
    assert other.speed_error_stance == pytest.approx(0.7 - REF_SPEED)
    assert one.height_error_constant == pytest.approx(0.0, abs=1e-9)
    assert other.height_error_constant == pytest.approx(0.01)
    assert one.jump_heights_asked == [] and other.jump_heights_asked == [0.35]
    assert one.deadline["safe"] == 0 and other.deadline["safe"] == 10
    assert one.peak_torques["right_wheel"] == 5.0 and other.peak_torques["right_wheel"] == 15.0


def test_metrics_command_gives_one_table_and_json_entry_per_robot(two: Path, tmp_path: Path,
                                                                   capsys):
    """Without --ns: a table per robot headed by its namespace, each with its own gaps
    line (robot2's 10 missing commands in robot2's only); the JSON holds one entry per
    robot in the one-robot layout plus the whole bag's gaps. With --ns: one table."""
    out_json = tmp_path / "m.json"
    assert metrics_main([str(two), "--json", str(out_json)]) == 0
    out = capsys.readouterr().out
    first, second = out.split("robot /robot2\n")
    assert first.startswith("robot /robot1\n")
    assert "speed error, stance, cruising            0.000 m/s" in first
    assert "speed error, stance, cruising            0.200 m/s" in second
    assert "recording gaps: none" in first
    assert "/robot2/joint_commands: 10 ticks missing (1 gap of 10)" in second
    data = json.loads(out_json.read_text())
    assert sorted(data["robots"]) == ["/robot1", "/robot2"]
    assert data["robots"]["/robot2"]["speed_error_stance"] == pytest.approx(0.2)
    assert data["robots"]["/robot1"]["recording_gaps"]["ticks_missing"] == 0
    assert data["robots"]["/robot2"]["recording_gaps"]["ticks_missing"] == 10
    assert data["recording_gaps"]["ticks_missing"] == 10
    assert bag_main(["metrics", str(two), "--ns", "robot1", "--json", str(out_json)]) == 0
    out = capsys.readouterr().out
    assert out.count("speed error, stance, cruising") == 1 and "robot /robot1" in out
    assert json.loads(out_json.read_text())["speed_error_stance"] == pytest.approx(0.0, abs=1e-9)


def test_one_robot_bag_is_handled_as_before(tmp_path: Path, capsys):
    """A bag of one robot in the root namespace or in /robot1 (start.sh --namespace):
    scored without --ns, one table with no robot heading, the JSON in the one-robot
    layout (metrics at the top level, as start.sh writes metrics.json)."""
    for ns in ("/", "/robot1"):
        bag = write_robots(tmp_path / ns.strip("/") / "b", [Robot(ns, speed=0.6)])
        out_json = tmp_path / f"{ns.strip('/')}.json"
        assert metrics_main([str(bag), "--json", str(out_json)]) == 0
        out = capsys.readouterr().out
        assert not out.startswith("robot ") and out.count("speed error, stance, cruising") == 1
        data = json.loads(out_json.read_text())
        assert "robots" not in data and data["speed_error_stance"] == pytest.approx(0.1)
        assert data["recording_gaps"]["clean"] is not None


def test_info_lists_robots_and_ns_selects(two: Path, capsys):
    """bag info: one Robots: line per namespace with its own gaps; --ns lists the
    robot's topics and the global ones only."""
    assert bag_main(["info", str(two)]) == 0
    out = capsys.readouterr().out
    assert "Robots:            /robot1: 7 topics, 2401 messages; recording gaps: none" in out
    assert "/robot2: 8 topics, 2392 messages; recording gaps: 10 ticks missing" in out
    assert bag_main(["info", str(two), "--ns", "robot2"]) == 0
    out = capsys.readouterr().out
    assert "/robot1/" not in out and "/diagnostics" not in out
    assert "Topic: /clock" in out and "Topic: /robot2/wbc/status" in out
    assert "Robot:             /robot2" in out


def test_plot_and_compare_refuse_without_ns_and_select_with_it(two: Path, tmp_path: Path,
                                                               capsys):
    """plot and compare of a bag of two robots without --ns: exit 2 and the message
    naming the robots; plot --ns robot2 draws robot2 into BAG/plots/robot2; compare of
    robot1 against robot2 of the same bag shows robot2's 0.2 m/s and 10 mm."""
    assert bag_main(["plot", str(two)]) == 2
    assert ("bag plot: the bag holds robots /robot1, /robot2: choose one with --ns"
            in capsys.readouterr().err)
    assert bag_main(["compare", str(two), str(two)]) == 2
    assert "choose one with --ns" in capsys.readouterr().err
    assert bag_main(["plot", str(two), "--ns", "robot2"]) == 0
    assert len(list((two / "plots" / "robot2").glob("*.png"))) == 8
    capsys.readouterr()
    assert bag_main(["compare", str(two), str(two), "--ns", "robot1", "--ns-b", "robot2"]) == 0
    out = capsys.readouterr().out
    assert "forward_speed          0.2" in out and "z                      0.01" in out


def test_replay_selection(two: Path):
    """Replay picks the robot's topics and the globals; relative topics name the robot's
    own; a bag of two robots without a namespace is refused, unless every topic asked
    for is absolute."""
    with Bag(two) as bag:
        names = list(bag.topics)
    chosen = select_for_robot(names, None, "robot2")
    assert "/clock" in chosen and "/robot2/joint_states" in chosen
    assert not any(t.startswith("/robot1/") for t in chosen) and "/diagnostics" not in chosen
    assert select_for_robot(names, ["cmd_vel", "wbc/status"], "robot2") == ["/robot2/wbc/status"]
    with pytest.raises(robots.NamespaceError, match="robots /robot1, /robot2: choose one"):
        select_for_robot(names, None, "")
    with pytest.raises(robots.NamespaceError, match="choose one"):
        select_for_robot(names, ["wbc/status"], "")
    assert select_for_robot(names, ["/robot1/wbc/status"], "") == ["/robot1/wbc/status"]
    one = [t for t in names if not t.startswith("/robot2/")]
    assert select_for_robot(one, ["wbc/status"], "") == ["/robot1/wbc/status"], "as before"
    assert select_for_robot(one, None, "") == sorted(one)


def test_compare_a_robot_of_two_with_a_one_robot_run(two: Path, tmp_path: Path, capsys):
    """compare --ns robot2 against a bag of robot2 alone (in the root namespace): the
    second bag's only robot is taken, and nothing differs; against robot1's data alone
    robot2's 0.2 m/s shows."""
    alone = write_robots(tmp_path / "alone", [Robot("/", speed=ROBOT2.speed,
                                                    height_offset=ROBOT2.height_offset)])
    assert bag_main(["compare", str(two), str(alone), "--ns", "robot2"]) == 0
    out = capsys.readouterr().out
    assert "common stamps: 400" in out and "forward_speed          0\n" in out
    assert "right_wheel.effort     10" in out, "robot2's efforts are offset by 10 N m"
    assert bag_main(["compare", str(two), str(alone), "--ns", "robot1"]) == 0
    assert "forward_speed          0.2" in capsys.readouterr().out


def test_a_robot_that_cannot_be_scored_does_not_hide_the_others(tmp_path: Path, capsys):
    """A bag of two robots, robot2 without wbc/status: robot1's table and JSON entry are
    written, robot2's reason is printed (naming its namespace), the exit status is 2."""
    bag = write_robots(tmp_path / "b", [Robot("/robot1"), Robot("/robot2", without=("wbc/status",))])
    out_json = tmp_path / "m.json"
    assert metrics_main([str(bag), "--json", str(out_json)]) == 2
    captured = capsys.readouterr()
    assert "robot /robot1" in captured.out and "robot /robot2" in captured.out
    assert "speed error, stance, cruising" in captured.out
    assert "no wbc/status, wbc/status reference of /robot2 in the bag" in captured.err
    assert list(json.loads(out_json.read_text())["robots"]) == ["/robot1"]
