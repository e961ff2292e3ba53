"""The ROS 2 node module run against a minimal stand-in for rclpy (rclpy is not installable
here): the node's own wiring — declared parameters with ranges, lazy subscription, the
worker, refused parameter changes, malformed frames — with real ROS 2 message data from
rosbags' Humble types after a CDR round trip."""

from __future__ import annotations

import importlib.util
import sys
import time
import types
from pathlib import Path

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

import clearwater

PKG = Path(__file__).resolve().parents[2] / "ros2" / "clearwater_ros2"
TS = get_typestore(Stores.ROS2_HUMBLE)


class _Msg:
    def __init__(self, **kw):
        self.__dict__.update(kw)


class _Header(_Msg):
    def __init__(self, **kw):
        super().__init__(stamp=None, frame_id="", **kw)


class _DiagnosticArray(_Msg):
    def __init__(self, **kw):
        super().__init__(header=_Header(), **kw)


class _Pub:
    def __init__(self, topic):
        self.topic, self.subs, self.sent = topic, 0, []

    def get_subscription_count(self):
        return self.subs

    def publish(self, msg):
        self.sent.append(msg)


class _Param:
    def __init__(self, name, value):
        self.name, self.value = name, value


class _Node:
    overrides: dict = {}

    def __init__(self, name):
        self.name, self.params, self.descriptors, self.pubs, self.subs = name, {}, {}, {}, []
        self.on_set, self.warnings = None, []

    def declare_parameter(self, name, default, descriptor):
        self.params[name] = self.overrides.get(name, default)
        self.descriptors[name] = descriptor
        return _Param(name, self.params[name])

    def has_parameter(self, name):
        return name in self.params

    def add_on_set_parameters_callback(self, cb):
        self.on_set = cb

    def create_publisher(self, cls, topic, qos):
        self.pubs[topic] = _Pub(topic)
        return self.pubs[topic]

    def create_subscription(self, cls, topic, cb, qos):
        sub = types.SimpleNamespace(topic=topic, cb=cb, qos=qos)
        self.subs.append(sub)
        return sub

    def destroy_subscription(self, sub):
        self.subs.remove(sub)

    def create_timer(self, period, cb):
        return None

    def get_logger(self):
        return types.SimpleNamespace(warning=self.warnings.append)

    def get_namespace(self):
        return "/camera"

    def get_fully_qualified_name(self):
        return "/camera/clearwater"

    def get_clock(self):
        return types.SimpleNamespace(now=lambda: types.SimpleNamespace(to_msg=lambda: "now"))


def _fake_ros2_modules() -> dict[str, types.ModuleType]:
    mods = {
        n: types.ModuleType(n)
        for n in (
            "rclpy",
            "rclpy.node",
            "rclpy.qos",
            "rcl_interfaces",
            "rcl_interfaces.msg",
            "sensor_msgs",
            "sensor_msgs.msg",
            "diagnostic_msgs",
            "diagnostic_msgs.msg",
        )
    }
    mods["rclpy.node"].Node = _Node
    q = mods["rclpy.qos"]
    q.QoSProfile = lambda **kw: kw
    q.ReliabilityPolicy = types.SimpleNamespace(BEST_EFFORT="best_effort", RELIABLE="reliable")
    q.HistoryPolicy = types.SimpleNamespace(KEEP_LAST="keep_last")
    r = mods["rcl_interfaces.msg"]
    r.ParameterDescriptor = lambda **kw: _Msg(floating_point_range=[], integer_range=[], **kw)
    r.FloatingPointRange = r.IntegerRange = _Msg
    r.SetParametersResult = _Msg
    s = mods["sensor_msgs.msg"]
    s.Image = s.CompressedImage = _Msg
    d = mods["diagnostic_msgs.msg"]
    d.DiagnosticArray, d.DiagnosticStatus, d.KeyValue = _DiagnosticArray, _Msg, _Msg
    return mods


@pytest.fixture
def ros2_node(monkeypatch):
    for name, mod in _fake_ros2_modules().items():
        monkeypatch.setitem(sys.modules, name, mod)
    spec = importlib.util.spec_from_file_location("clearwater_ros2_node_fake", PKG / "clearwater_ros2" / "node.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    monkeypatch.setattr(_Node, "overrides", {"method": "identity", "smoothing": False})
    node = module._make_node(sys.modules["rclpy"])
    yield node
    node.stop()


def _ros2_image(rgb, sec):
    T = TS.types
    hdr = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=7), frame_id="cam")
    msg = T["sensor_msgs/msg/Image"](
        header=hdr,
        height=rgb.shape[0],
        width=rgb.shape[1],
        encoding="rgb8",
        is_bigendian=0,
        step=rgb.shape[1] * 3,
        data=rgb.reshape(-1),
    )
    return TS.deserialize_cdr(TS.serialize_cdr(msg, "sensor_msgs/msg/Image"), "sensor_msgs/msg/Image")


def _wait(pred, timeout=10.0):
    deadline = time.monotonic() + timeout
    while not pred() and time.monotonic() < deadline:
        time.sleep(0.01)
    return pred()


def test_ros2_node_declares_ranges_and_uses_sensor_and_reliable_qos(ros2_node):
    node = ros2_node
    assert node.descriptors["time_constant"].floating_point_range[0].from_value == 0.01
    assert node.descriptors["jpeg_quality"].integer_range[0].to_value == 100
    pub = node.pubs["image_enhanced"]
    assert node.subs == []  # nobody listens: no subscription
    pub.subs = 1
    node._tick()
    (sub,) = node.subs
    assert sub.topic == "image_raw" and sub.qos == {"reliability": "best_effort", "history": "keep_last", "depth": 1}
    pub.subs = 0
    node._tick()
    assert node.subs == []


def test_ros2_node_publishes_enhanced_frame_with_the_input_header(ros2_node):
    node = ros2_node
    pub = node.pubs["image_enhanced"]
    pub.subs = 1
    node._tick()
    rgb = np.random.default_rng(5).integers(0, 256, (6, 8, 3), dtype=np.uint8)
    msg = _ros2_image(rgb, 11)
    node.subs[0].cb(msg)
    assert _wait(lambda: len(pub.sent) == 1)
    out = pub.sent[0]
    assert out.header is msg.header and out.encoding == "rgb8" and out.step == 24
    np.testing.assert_array_equal(
        np.frombuffer(out.data, np.uint8).reshape(6, 8, 3), clearwater.enhance(rgb, "identity")
    )
    diag = node.pubs["/diagnostics"].sent[-1]
    assert diag.status[0].name == "clearwater: /camera/clearwater"


def test_ros2_node_refuses_bad_parameters_and_survives_malformed_frames(ros2_node):
    node = ros2_node
    res = node.on_set([_Param("time_constant", -1.0)])
    assert res.successful is False and "time_constant" in res.reason
    assert node.on_set([_Param("jpeg_quality", 50)]).successful is True
    assert node.core.values["jpeg_quality"] == 50
    pub = node.pubs["image_enhanced"]
    pub.subs = 1
    node._tick()
    bad = _ros2_image(np.zeros((4, 4, 3), np.uint8), 1)
    bad.encoding = "nv12_nope"
    node.subs[0].cb(bad)
    assert _wait(lambda: node.diag.malformed == 1)
    assert any("malformed" in w for w in node.warnings)
    node.subs[0].cb(_ros2_image(np.zeros((4, 4, 3), np.uint8), 2))
    assert _wait(lambda: len(pub.sent) == 1)


def test_ros2_node_declares_a_new_methods_parameters_after_a_method_change(ros2_node):
    from clearwater.methods import get_method

    try:
        new = get_method("simplest-color-balance")
    except (ImportError, ValueError) as exc:
        pytest.skip(f"simplest-color-balance not available: {exc}")
    node = ros2_node
    assert node.on_set([_Param("method", new.name)]).successful is True
    node._tick()
    for p in new.params:
        assert node.has_parameter(p.name) and node.params[p.name] == p.default
        assert node.descriptors[p.name].floating_point_range[0].to_value == p.high
