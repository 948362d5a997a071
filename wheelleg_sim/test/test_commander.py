"""One commander per robot: the publisher bookkeeping of the simulator (no DDS)."""

from wheelleg_sim.command_gate import ERROR, OK, WARN
from wheelleg_common.publisher_id import gid_bytes
from wheelleg_sim.commander import CommanderWatch, Publisher

CONTROLLER = Publisher("/controller", bytes(range(16)))
ROGUE = Publisher("/rogue", bytes(range(100, 116)))


def test_gid_bytes_from_endpoint_info_lists():
    """TopicEndpointInfo.endpoint_gid is a list of ints (16, or 24 with zero padding on
    older rmw): the 16 bytes rmw_message_info_t carries."""
    assert gid_bytes(list(range(16))) == bytes(range(16))
    assert gid_bytes(list(range(16)) + [0] * 8) == bytes(range(16))
    assert gid_bytes(b"\x01\x02") == b"\x01\x02" + b"\0" * 14


def test_the_first_valid_command_claims_and_others_are_foreign():
    watch = CommanderWatch("joint_commands", attributable=True)
    assert watch.commander_present(), "before the first graph check: assumed present"
    assert watch.update([CONTROLLER]) == []
    assert not watch.is_foreign(ROGUE.gid), "nothing claimed yet"
    line = watch.claim(CONTROLLER.gid, 0.0)
    assert line.startswith(f"commander: /controller (gid {CONTROLLER.gid.hex()}) claims")
    assert watch.claim(ROGUE.gid, 1.0) is None, "one claim at a time"
    assert watch.is_foreign(ROGUE.gid) and not watch.is_foreign(CONTROLLER.gid)
    assert watch.status(started=True) is None


def test_a_second_publisher_is_an_error_naming_both():
    watch = CommanderWatch("joint_commands", attributable=True)
    watch.update([CONTROLLER])
    watch.claim(CONTROLLER.gid, 0.0)
    lines = watch.update([CONTROLLER, ROGUE])
    assert len(lines) == 1 and lines[0][0] == ERROR
    text = lines[0][1]
    assert text.startswith("2 publishers on joint_commands: /controller (gid ")
    assert f"/rogue (gid {ROGUE.gid.hex()})" in text
    assert "applying the commander /controller" in text
    assert watch.status(started=True)[0] == ERROR
    assert watch.update([CONTROLLER, ROGUE]) == [], "logged once, while it lasts"
    level, text = watch.update([CONTROLLER])[0]
    assert level == OK and "one publisher on joint_commands again" in text
    assert watch.values()["joint_commands_publishers"] == "1"
    assert watch.max_publishers == 2


def test_not_attributable_says_so():
    watch = CommanderWatch("joint_commands", attributable=False)
    watch.update([CONTROLLER, ROGUE])
    assert watch.claim(CONTROLLER.gid, 0.0) is None
    assert not watch.is_foreign(ROGUE.gid)
    level, text = watch.status(started=True)
    assert level == ERROR and text.endswith("; commands not attributable")
    assert watch.values()["commands_attributable"] == "false"


def test_the_claim_is_released_when_the_commander_leaves():
    """A restarted controller (a new GID) can claim once the old one left the graph; no
    publisher at all while sim time runs is an ERROR."""
    watch = CommanderWatch("joint_commands", attributable=True)
    watch.update([CONTROLLER])
    watch.claim(CONTROLLER.gid, 0.0)
    lines = watch.update([])
    assert lines[0][0] == WARN and "the commander /controller" in lines[0][1]
    assert not watch.commander_present()
    assert watch.status(started=True) == (ERROR, "no publisher on joint_commands: no commander")
    restarted = Publisher("/controller", bytes(range(50, 66)))
    watch.update([restarted])
    assert watch.claim(restarted.gid, 3.0) is not None
    assert watch.commander_present()


def test_a_commander_seen_before_discovery_is_named_later():
    watch = CommanderWatch("joint_commands", attributable=True)
    watch.update([])
    watch.claim(CONTROLLER.gid, 0.0)
    assert watch.commander_label.startswith("unknown node")
    watch.update([CONTROLLER])
    assert watch.commander_label.startswith("/controller")
