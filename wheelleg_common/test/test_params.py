"""Reading ROS 2 parameter files into config dataclasses (no rclpy)."""

from dataclasses import dataclass

import pytest

from wheelleg_common.params import ParameterError, dataclass_from_params, read_params_file


@dataclass(frozen=True)
class Inner:
    gain: float
    names: tuple[str, ...]


@dataclass(frozen=True)
class Outer:
    rate: float
    enabled: bool
    inner: Inner


def test_nested_sections_and_node_override(tmp_path):
    """The /** section and the node's own section merge (node wins); nesting flattens to
    dotted names; ints become floats; lists become tuples."""
    path = tmp_path / "p.yaml"
    path.write_text(
        "/**:\n  ros__parameters:\n    rate: 100\n    enabled: true\n"
        "    inner:\n      gain: 1.5\n      names: [a, b]\n"
        "sim:\n  ros__parameters:\n    rate: 500\n"
    )
    params = read_params_file(path, "sim")
    assert params == {"rate": 500, "enabled": True, "inner.gain": 1.5, "inner.names": ["a", "b"]}
    config = dataclass_from_params(Outer, params)
    assert config == Outer(rate=500.0, enabled=True, inner=Inner(gain=1.5, names=("a", "b")))


@pytest.mark.parametrize(
    "params, message",
    [
        ({"enabled": True, "inner.gain": 1.0, "inner.names": []}, "missing parameter 'rate'"),
        ({"rate": 1.0, "enabled": True, "inner.gain": 1.0, "inner.names": [], "x": 1},
         "unknown parameter"),
        ({"rate": "fast", "enabled": True, "inner.gain": 1.0, "inner.names": []}, "not of type"),
        ({"rate": 1.0, "enabled": 1, "inner.gain": 1.0, "inner.names": []}, "not of type"),
    ],
)
def test_errors_name_the_parameter(params, message):
    """Missing, unknown and mistyped parameters are errors that name the parameter."""
    with pytest.raises(ParameterError, match=message):
        dataclass_from_params(Outer, params)
