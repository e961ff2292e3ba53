"""The ROS 2 node's logic without rclpy: ROS 2 message types from rosbags, a CDR round trip,
and the ament_python package's files."""

from __future__ import annotations

import configparser
import importlib.util
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

import clearwater
from clearwater.ros.node_logic import NODE_PARAMS, EnhancerCore, parameter_specs, stamp_seconds

TS = get_typestore(Stores.ROS2_HUMBLE)
T = TS.types
PKG = Path(__file__).resolve().parents[2] / "ros2" / "clearwater_ros2"


def _cdr_round_trip(msg, msgtype: str):
    return TS.deserialize_cdr(TS.serialize_cdr(msg, msgtype), msgtype)


def _image(rgb: np.ndarray, encoding: str, sec: int, nanosec: int):
    data = rgb[:, :, ::-1] if encoding == "bgr8" else rgb
    hdr = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id="cam")
    return T["sensor_msgs/msg/Image"](
        header=hdr,
        height=rgb.shape[0],
        width=rgb.shape[1],
        encoding=encoding,
        is_bigendian=0,
        step=rgb.shape[1] * 3,
        data=np.ascontiguousarray(data).reshape(-1),
    )


@pytest.mark.parametrize("encoding", ["bgr8", "rgb8"])
def test_ros2_image_through_cdr_and_core_keeps_header_and_equals_enhance(encoding):
    rgb = np.random.default_rng(3).integers(0, 256, (10, 12, 3), dtype=np.uint8)
    received = _cdr_round_trip(_image(rgb, encoding, 42, 123_456_789), "sensor_msgs/msg/Image")
    core = EnhancerCore({"method": "identity", "smoothing": False})
    out, _ = core.process_image(received, stamp_seconds(received.header.stamp))
    msg = T["sensor_msgs/msg/Image"](
        header=received.header,
        height=out.height,
        width=out.width,
        encoding=out.encoding,
        is_bigendian=out.is_bigendian,
        step=out.step,
        data=out.data,
    )
    back = _cdr_round_trip(msg, "sensor_msgs/msg/Image")
    assert (back.header.stamp.sec, back.header.stamp.nanosec, back.header.frame_id) == (42, 123_456_789, "cam")
    assert back.encoding == encoding and back.step == 36
    pixels = back.data.reshape(10, 12, 3)
    pixels = pixels[:, :, ::-1] if encoding == "bgr8" else pixels
    np.testing.assert_array_equal(pixels, clearwater.enhance(rgb, "identity"))


def test_ros2_compressed_image_through_cdr():
    import cv2

    rgb = np.random.default_rng(4).integers(0, 256, (8, 8, 3), dtype=np.uint8)
    ok, png = cv2.imencode(".png", rgb[:, :, ::-1])
    hdr = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id="cam")
    msg = _cdr_round_trip(
        T["sensor_msgs/msg/CompressedImage"](header=hdr, format="png", data=png.reshape(-1)),
        "sensor_msgs/msg/CompressedImage",
    )
    fmt, data = EnhancerCore({"method": "identity"}).process_compressed(msg, 1.0)
    out = _cdr_round_trip(
        T["sensor_msgs/msg/CompressedImage"](header=msg.header, format=fmt, data=data),
        "sensor_msgs/msg/CompressedImage",
    )
    assert out.format == "bgr8; png compressed bgr8"
    np.testing.assert_array_equal(cv2.imdecode(out.data, cv2.IMREAD_COLOR)[:, :, ::-1], rgb)


def _load_node_module():
    spec = importlib.util.spec_from_file_location("clearwater_ros2_node", PKG / "clearwater_ros2" / "node.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # must not need rclpy
    return module


def test_ros2_node_module_imports_without_rclpy_and_declares_ranges():
    node = _load_node_module()
    by_name = {p.name: node.descriptor_fields(p) for p in NODE_PARAMS}
    assert by_name["time_constant"] == {
        "description": "smoothing time constant, seconds",
        "type": "double",
        "range": (0.01, 60.0),
        "additional_constraints": "",
    }
    assert by_name["jpeg_quality"]["type"] == "integer" and by_name["jpeg_quality"]["range"] == (1, 100)
    assert by_name["smoothing"]["range"] is None and by_name["smoothing"]["type"] == "bool"
    assert "identity" in by_name["method"]["additional_constraints"]


def test_ros2_package_xml_is_format_3_ament_python():
    root = ET.parse(PKG / "package.xml").getroot()
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == "clearwater_ros2"
    assert root.find("export").findtext("build_type") == "ament_python"
    deps = {e.text for e in root.findall("exec_depend")}
    assert {"rclpy", "sensor_msgs", "diagnostic_msgs"} <= deps


def test_ros2_setup_installs_marker_and_scripts_where_ros2_run_looks():
    cfg = configparser.ConfigParser()
    cfg.read(PKG / "setup.cfg")
    assert cfg["install"]["install_scripts"] == "$base/lib/clearwater_ros2"
    assert (PKG / "resource" / "clearwater_ros2").is_file()
    setup = (PKG / "setup.py").read_text()
    assert '"share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]' in setup
    assert "clearwater_node = {PACKAGE}.node:main" in setup
    assert (PKG / "launch" / "clearwater.launch.py").is_file()


def test_ros2_params_yaml_has_every_node_parameter_with_its_default():
    text = (PKG / "config" / "params.yaml").read_text()
    assert re.search(r"^/\*\*:\n  ros__parameters:\n", text, re.M)
    found = dict(re.findall(r"^    (\w+): (\S+)$", text, re.M))
    assert set(found) == {p.name for p in NODE_PARAMS}
    for p in NODE_PARAMS:
        written = {"true": True, "false": False}.get(found[p.name], found[p.name])
        assert p.check(p.kind(written) if p.kind is not bool else written) == p.default, p.name
    assert [p.name for p in parameter_specs("identity")] == [p.name for p in NODE_PARAMS]
