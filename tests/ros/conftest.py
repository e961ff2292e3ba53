"""Fixtures for the ROS 1 end-to-end tests: a private master, a test node, node processes.

Everything is skipped where Debian's rospy cannot be imported. The master is
``rosmaster --core`` on 127.0.0.1 on a free port; every process started here is
stopped by its process id.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import warnings

import pytest


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(proc: subprocess.Popen, timeout: float = 5.0) -> None:
    """SIGINT (rospy shuts down cleanly), then SIGKILL, by this process's id only."""
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout)


@pytest.fixture(scope="session")
def rospy():
    """Debian's rospy (through clearwater's helper), or skip."""
    from clearwater.ros._rospy import import_rospy

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Debian's ROS 1 modules may use deprecated APIs
        try:
            mod = import_rospy()
            import diagnostic_msgs.msg  # noqa: F401
            import dynamic_reconfigure.client  # noqa: F401
            import sensor_msgs.msg  # noqa: F401
        except ImportError as exc:
            pytest.skip(f"rospy not importable: {str(exc).splitlines()[0]}")
    return mod


@pytest.fixture(scope="session")
def ros_env(tmp_path_factory, rospy) -> dict:
    """Environment of a private ROS master on 127.0.0.1 (started here, stopped at the end)."""
    port = _free_port()
    home = tmp_path_factory.mktemp("ros_home")
    env = dict(
        os.environ,
        ROS_MASTER_URI=f"http://127.0.0.1:{port}",
        ROS_IP="127.0.0.1",
        ROS_HOME=str(home),
        ROS_LOG_DIR=str(home / "log"),
        PYTHONUNBUFFERED="1",
    )
    env.pop("ROS_HOSTNAME", None)
    master = subprocess.Popen(
        ["rosmaster", "--core", "-p", str(port)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.monotonic() + 10
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
            break
        except OSError:
            if master.poll() is not None or time.monotonic() > deadline:
                _stop(master)
                pytest.fail(f"rosmaster did not start on port {port}")
            time.sleep(0.05)
    # this test process talks to the same master
    saved = {k: os.environ.get(k) for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME", "ROS_LOG_DIR")}
    os.environ.update({k: env[k] for k in saved})
    yield env
    for k, v in saved.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v
    _stop(master)


@pytest.fixture(scope="session")
def ros_client(rospy, ros_env):
    """This test process as a rospy node (init_node may run once per process)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rospy.init_node("clearwater_test_client", anonymous=True, disable_signals=True)
    yield rospy
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rospy.signal_shutdown("tests done")


@pytest.fixture
def start_node(ros_env, ros_client, tmp_path):
    """Start ``python -m clearwater.ros.ros1_node`` in a namespace with private params."""
    procs: list[subprocess.Popen] = []

    def start(ns: str, params: dict | None = None, *args: str) -> subprocess.Popen:
        rospy = ros_client
        for key, value in (params or {}).items():
            rospy.set_param(f"{ns}/clearwater/{key}", value)
        log_path = tmp_path / f"node{len(procs)}.log"
        cmd = [sys.executable, "-m", "clearwater.ros.ros1_node", f"__ns:={ns}", "__name:=clearwater", *args]
        with open(log_path, "w") as log:
            proc = subprocess.Popen(cmd, env=ros_env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        proc.log_path = log_path
        procs.append(proc)
        import rosgraph

        master = rosgraph.Master("/clearwater_test_client")
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            if proc.poll() is not None:
                raise RuntimeError(f"node exited with {proc.returncode}:\n{proc.log_path.read_text()}")
            if f"{ns}/clearwater/set_parameters" in dict(master.getSystemState()[2]):
                return proc  # the node is up: its dynamic_reconfigure service is registered
            time.sleep(0.1)
        raise RuntimeError(f"node did not come up:\n{proc.log_path.read_text()}")

    yield start
    for p in procs:
        _stop(p)
