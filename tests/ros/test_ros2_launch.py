"""The ROS 2 launch file, loaded against minimal stand-ins for ``launch``, ``launch_ros``
and ``ament_index_python`` (not installable here): it runs ``clearwater warmup`` for the
launch's method first, and starts the node only when the warm-up has exited."""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path

import pytest

LAUNCH = Path(__file__).resolve().parents[2] / "ros2" / "clearwater_ros2" / "launch" / "clearwater.launch.py"


class _Action:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class LaunchConfiguration(_Action):
    def __eq__(self, other):
        return isinstance(other, LaunchConfiguration) and self.args == other.args


class ExecuteProcess(_Action): ...


class Node(_Action): ...


class DeclareLaunchArgument(_Action): ...


class RegisterEventHandler(_Action): ...


class OnProcessExit(_Action): ...


class LaunchDescription(list): ...


@pytest.fixture()
def description(monkeypatch):
    mods = {
        "launch": {"LaunchDescription": LaunchDescription},
        "launch.actions": {
            "DeclareLaunchArgument": DeclareLaunchArgument,
            "ExecuteProcess": ExecuteProcess,
            "RegisterEventHandler": RegisterEventHandler,
        },
        "launch.event_handlers": {"OnProcessExit": OnProcessExit},
        "launch.substitutions": {"LaunchConfiguration": LaunchConfiguration},
        "launch_ros": {},
        "launch_ros.actions": {"Node": Node},
        "ament_index_python": {},
        "ament_index_python.packages": {"get_package_share_directory": lambda pkg: f"/share/{pkg}"},
    }
    for name, attrs in mods.items():
        monkeypatch.setitem(sys.modules, name, types.SimpleNamespace(**attrs))
    spec = importlib.util.spec_from_file_location("clearwater_launch", LAUNCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.generate_launch_description()


def test_launch_runs_warmup_for_the_method_before_the_node(description):
    procs = [a for a in description if isinstance(a, ExecuteProcess)]
    assert len(procs) == 1
    assert procs[0].kwargs["cmd"] == ["clearwater", "warmup", "--method", LaunchConfiguration("method")]
    assert not [a for a in description if isinstance(a, Node)], (
        "the node must wait for the warm-up, not start beside it"
    )
    handlers = [a.args[0] for a in description if isinstance(a, RegisterEventHandler)]
    assert len(handlers) == 1 and isinstance(handlers[0], OnProcessExit)
    assert handlers[0].kwargs["target_action"] is procs[0]
    (node,) = handlers[0].kwargs["on_exit"]
    assert isinstance(node, Node) and node.kwargs["executable"] == "clearwater_node"
    assert {"method": LaunchConfiguration("method")} in node.kwargs["parameters"]
