"""config/sros2/wheelleg_policy.xml: a well-formed SROS2 policy (version 0.2.0, enclaves,
profiles) that allows every topic each node's source publishes and subscribes to, and
every action it serves (execute) or calls."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
POLICY = REPO / "config" / "sros2" / "wheelleg_policy.xml"
NODES = {  # node name -> its source
    "simulator": "wheelleg_sim/wheelleg_sim/ros/sim_node.py",
    "planner": "wheelleg_planner/wheelleg_planner/ros/planner_node.py",
    "scenario": "wheelleg_planner/wheelleg_planner/ros/scenario_node.py",
    "controller": "wheelleg_control/wheelleg_control/ros/controller_node.py",
    "path_follower": "wheelleg_navigation/wheelleg_navigation/ros/path_follower_node.py",
    "obstacle_detector":
        "wheelleg_perception/wheelleg_perception/ros/obstacle_detector_node.py",
}
_CALL = re.compile(r'create_(publisher|subscription)\(\s*\w+,\s*"([^"]+)"')
_ACTION = re.compile(r'Action(Server|Client)\(\s*[\w.]+,\s*[\w.]+,\s*"([^"]+)"')
VERBS = ("publish", "subscribe", "execute", "call")


def _policy() -> dict[str, dict[str, set[str]]]:
    root = ET.parse(POLICY).getroot()
    assert root.tag == "policy" and root.get("version") == "0.2.0"
    allowed: dict[str, dict[str, set[str]]] = {}
    for enclave in root.find("enclaves"):
        assert enclave.get("path").startswith("/wheelleg/")
        for profile in enclave.find("profiles"):
            rules = allowed.setdefault(profile.get("node"), {verb: set() for verb in VERBS})
            for topics in profile.findall("topics"):
                for verb in ("publish", "subscribe"):
                    if topics.get(verb) == "ALLOW":
                        rules[verb] |= {t.text for t in topics.findall("topic")}
            for actions in profile.findall("actions"):
                for verb in ("execute", "call"):
                    if actions.get(verb) == "ALLOW":
                        rules[verb] |= {a.text for a in actions.findall("action")}
    return allowed


@pytest.mark.parametrize("node", sorted(NODES))
def test_policy_allows_what_the_node_uses(node):
    """Each create_publisher / create_subscription with a literal topic, and each
    ActionServer / ActionClient with a literal action name, in the node's source is
    allowed to that node's profile."""
    source = (REPO / NODES[node]).read_text()
    used = {verb: set() for verb in VERBS}
    for kind, topic in _CALL.findall(source):
        used["publish" if kind == "publisher" else "subscribe"].add(topic)
    for kind, action in _ACTION.findall(source):
        used["execute" if kind == "Server" else "call"].add(action)
    allowed = _policy()[node]
    for verb in VERBS:
        missing = used[verb] - allowed[verb]
        assert not missing, f"{node} may not {verb} {sorted(missing)} in {POLICY.name}"
