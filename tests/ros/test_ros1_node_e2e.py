"""The ROS 1 node end to end: a real master, the node as a process, frames over TCP."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import clearwater
from clearwater.methods import get_method

# Debian's rospy threads call deprecated threading APIs (notifyAll); under
# filterwarnings=error that would break its registration with the master.
# It also leaves sockets of closed connections to the garbage collector.
pytestmark = [
    pytest.mark.ros,
    pytest.mark.filterwarnings("ignore::DeprecationWarning:rospy"),
    pytest.mark.filterwarnings("ignore::DeprecationWarning:dynamic_reconfigure"),
    pytest.mark.filterwarnings("ignore:Exception ignored in. <socket.socket:pytest.PytestUnraisableExceptionWarning"),
]

# A cheap method with global statistics and a parameter that visibly changes the output.
PARAM_METHOD, PARAM_NAME, PARAM_VALUES = "simplest-color-balance", "s1", (0.0, 20.0)


def _param_method_or_skip() -> str:
    try:
        get_method(PARAM_METHOD)
    except (ImportError, ValueError) as exc:
        pytest.skip(f"{PARAM_METHOD} not available yet: {exc}")
    return PARAM_METHOD


def _frame(seed: int, h: int = 48, w: int = 64) -> np.ndarray:
    """A bluish test frame with a gradient (so stretching changes it)."""
    rng = np.random.default_rng(seed)
    base = np.linspace(40, 160, w)[None, :, None] * np.array([0.5, 0.9, 1.0])
    noise = rng.integers(0, 40, size=(h, w, 3))
    return np.clip(base + noise, 0, 255).astype(np.uint8)


def _image_msg(rospy, rgb: np.ndarray, *, stamp_ns: int, frame_id: str = "cam_optical", encoding: str = "bgr8"):
    from sensor_msgs.msg import Image

    data = rgb[:, :, ::-1] if encoding == "bgr8" else rgb
    msg = Image(
        height=rgb.shape[0],
        width=rgb.shape[1],
        encoding=encoding,
        is_bigendian=0,
        step=rgb.shape[1] * 3,
        data=np.ascontiguousarray(data).tobytes(),
    )
    msg.header.stamp = rospy.Time(stamp_ns // 10**9, stamp_ns % 10**9)
    msg.header.frame_id = frame_id
    return msg


class _Collector:
    def __init__(self):
        self.msgs = []
        self.cond = threading.Condition()

    def __call__(self, msg):
        with self.cond:
            self.msgs.append(msg)
            self.cond.notify_all()

    def wait_for(self, pred, timeout: float = 10.0):
        deadline = time.monotonic() + timeout
        with self.cond:
            while not pred(self.msgs):
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self.cond.wait(left)
            return True


def _wire(rospy, ns: str, collector, topic: str = "image_enhanced"):
    """Publisher on ns/image_raw, subscriber on ns/<topic>; both connected."""
    from sensor_msgs.msg import Image

    pub = rospy.Publisher(f"{ns}/image_raw", Image, queue_size=100)
    sub = rospy.Subscriber(f"{ns}/{topic}", Image, collector, queue_size=100, buff_size=2**24)
    deadline = time.monotonic() + 15
    while pub.get_num_connections() == 0 or sub.get_num_connections() == 0:
        if time.monotonic() > deadline:
            raise RuntimeError("node did not connect")
        time.sleep(0.05)
    return pub, sub


def _decode_bgr8(msg) -> np.ndarray:
    assert_shape = (msg.height, msg.width, 3)
    return np.frombuffer(msg.data, np.uint8).reshape(assert_shape)[:, :, ::-1]


def _header_tuple(h):
    return (h.seq, h.stamp.secs, h.stamp.nsecs, h.frame_id)


def _send_and_collect(pub, collector, msgs, *, spacing: float = 0.15):
    """Publish one at a time (so none is dropped); True once as many more came back."""
    start = len(collector.msgs)
    for m in msgs:
        pub.publish(m)
        time.sleep(spacing)
    return collector.wait_for(lambda got: len(got) >= start + len(msgs))


def test_ros1_node_output_header_and_pixels_equal_enhance(ros_client, start_node):
    rospy = ros_client
    method = _param_method_or_skip()
    start_node("/cam_a", {"method": method, "smoothing": False})
    got = _Collector()
    pub, sub = _wire(rospy, "/cam_a", got)
    frames = [_frame(i) for i in range(3)]
    msgs = [_image_msg(rospy, f, stamp_ns=1_700_000_000_000_000_000 + i * 33_000_000) for i, f in enumerate(frames)]
    assert _send_and_collect(pub, got, msgs), "node published fewer frames than it was sent"
    for sent, frame, out in zip(msgs, frames, got.msgs, strict=False):
        assert _header_tuple(out.header) == _header_tuple(sent.header)
        assert out.encoding == "bgr8" and (out.height, out.width) == frame.shape[:2]
        np.testing.assert_array_equal(_decode_bgr8(out), clearwater.enhance(frame, method))
    pub.unregister()
    sub.unregister()


def test_ros1_node_first_frame_with_smoothing_equals_enhance_on_rgb8(ros_client, start_node):
    rospy = ros_client
    method = _param_method_or_skip()
    start_node("/cam_b", {"method": method})
    got = _Collector()
    pub, sub = _wire(rospy, "/cam_b", got)
    frame = _frame(7)
    assert _send_and_collect(pub, got, [_image_msg(rospy, frame, stamp_ns=5 * 10**9, encoding="rgb8")])
    out = got.msgs[0]
    assert out.encoding == "rgb8"
    np.testing.assert_array_equal(
        np.frombuffer(out.data, np.uint8).reshape(frame.shape), clearwater.enhance(frame, method)
    )
    pub.unregister()
    sub.unregister()


def test_ros1_node_parameter_change_by_dynamic_reconfigure_takes_effect(ros_client, start_node):
    import dynamic_reconfigure.client

    rospy = ros_client
    method = _param_method_or_skip()
    lo, hi = PARAM_VALUES
    start_node("/cam_c", {"method": method, "smoothing": False, PARAM_NAME: lo})
    got = _Collector()
    pub, sub = _wire(rospy, "/cam_c", got)
    frame = _frame(3)
    assert _send_and_collect(pub, got, [_image_msg(rospy, frame, stamp_ns=10**9)])
    np.testing.assert_array_equal(_decode_bgr8(got.msgs[0]), clearwater.enhance(frame, method, **{PARAM_NAME: lo}))
    client = dynamic_reconfigure.client.Client("/cam_c/clearwater", timeout=10)
    result = client.update_configuration({PARAM_NAME: hi})
    assert result[PARAM_NAME] == hi
    assert _send_and_collect(pub, got, [_image_msg(rospy, frame, stamp_ns=2 * 10**9)])
    expected_hi = clearwater.enhance(frame, method, **{PARAM_NAME: hi})
    assert not np.array_equal(expected_hi, clearwater.enhance(frame, method, **{PARAM_NAME: lo}))
    np.testing.assert_array_equal(_decode_bgr8(got.msgs[1]), expected_hi)
    # the server mirrors the new value on the parameter server
    assert rospy.get_param(f"/cam_c/clearwater/{PARAM_NAME}") == hi
    client.close()
    pub.unregister()
    sub.unregister()


def test_ros1_node_method_change_by_rosparam_takes_effect(ros_client, start_node):
    rospy = ros_client
    method = _param_method_or_skip()
    start_node("/cam_d", {"method": "identity", "smoothing": False})
    got = _Collector()
    pub, sub = _wire(rospy, "/cam_d", got)
    frame = _frame(4)
    assert _send_and_collect(pub, got, [_image_msg(rospy, frame, stamp_ns=10**9)])
    np.testing.assert_array_equal(_decode_bgr8(got.msgs[0]), frame)
    rospy.set_param("/cam_d/clearwater/method", method)
    expected = clearwater.enhance(frame, method)
    assert not np.array_equal(expected, frame)
    # the node re-reads its parameters every second: send until the change shows (10 s at most)
    deadline, i = time.monotonic() + 10, 2
    while time.monotonic() < deadline:
        assert _send_and_collect(pub, got, [_image_msg(rospy, frame, stamp_ns=i * 10**9)])
        if np.array_equal(_decode_bgr8(got.msgs[-1]), expected):
            break
        i += 1
        time.sleep(0.2)
    np.testing.assert_array_equal(_decode_bgr8(got.msgs[-1]), expected)
    # dynamic_reconfigure now offers the new method's parameters
    import dynamic_reconfigure.client

    client = dynamic_reconfigure.client.Client("/cam_d/clearwater", timeout=10)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        names = {p["name"] for p in client.get_parameter_descriptions(timeout=5)}
        if PARAM_NAME in names:
            break
        time.sleep(0.2)
    assert PARAM_NAME in names
    client.update_configuration({PARAM_NAME: PARAM_VALUES[1]})
    assert _send_and_collect(pub, got, [_image_msg(rospy, frame, stamp_ns=(i + 1) * 10**9)])
    np.testing.assert_array_equal(
        _decode_bgr8(got.msgs[-1]), clearwater.enhance(frame, method, **{PARAM_NAME: PARAM_VALUES[1]})
    )
    client.close()
    pub.unregister()
    sub.unregister()


def test_ros1_node_drops_a_burst_and_ends_on_the_newest_frame(ros_client, start_node):
    from diagnostic_msgs.msg import DiagnosticArray

    rospy = ros_client
    start_node("/cam_e", {"method": "identity"})
    got = _Collector()
    pub, sub = _wire(rospy, "/cam_e", got)
    diags = _Collector()
    dsub = rospy.Subscriber("/diagnostics", DiagnosticArray, diags, queue_size=10)
    big = np.zeros((1080, 1920, 3), np.uint8)
    n = 25
    msgs = [_image_msg(rospy, big, stamp_ns=(i + 1) * 10**9) for i in range(n)]
    for m in msgs:
        pub.publish(m)  # as fast as the publisher goes
    last = msgs[-1].header.stamp.secs
    assert got.wait_for(lambda g: any(m.header.stamp.secs == last for m in g), timeout=30), (
        "newest frame never came out"
    )
    time.sleep(0.5)
    stamps = [m.header.stamp.secs for m in got.msgs]
    assert len(stamps) < n, "every frame of the burst was processed: frames were queued, not dropped"
    assert stamps == sorted(stamps) and stamps[-1] == last

    def dropped(ds):
        for arr in ds:
            for st in arr.status:
                if st.name.startswith("clearwater: /cam_e/"):
                    vals = {kv.key: kv.value for kv in st.values}
                    if int(vals["frames dropped"]) + int(vals["frames processed"]) >= n - 1:
                        return int(vals["frames dropped"])
        return None

    assert diags.wait_for(lambda ds: dropped(ds) is not None, timeout=5), "diagnostics did not report the burst"
    assert dropped(diags.msgs) > 0
    dsub.unregister()
    pub.unregister()
    sub.unregister()


def test_ros1_node_survives_malformed_messages(ros_client, start_node):
    rospy = ros_client
    proc = start_node("/cam_f", {"method": "identity"})
    got = _Collector()
    pub, sub = _wire(rospy, "/cam_f", got)
    frame = _frame(5)
    short = _image_msg(rospy, frame, stamp_ns=10**9)
    short.data = short.data[:-7]  # wrong size
    unknown = _image_msg(rospy, frame, stamp_ns=2 * 10**9)
    unknown.encoding = "yuv_wat"
    for bad in (short, unknown):
        pub.publish(bad)
        time.sleep(0.2)
    good = _image_msg(rospy, frame, stamp_ns=3 * 10**9)
    assert _send_and_collect(pub, got, [good])
    assert proc.poll() is None
    assert [m.header.stamp.secs for m in got.msgs] == [3]
    np.testing.assert_array_equal(_decode_bgr8(got.msgs[0]), frame)
    assert "malformed" in proc.log_path.read_text()
    # an invalid value on the parameter server is refused once and the node goes on
    rospy.set_param("/cam_f/clearwater/time_constant", -1.0)
    time.sleep(2.5)  # two parameter polls
    assert _send_and_collect(pub, got, [_image_msg(rospy, frame, stamp_ns=4 * 10**9)])
    assert proc.poll() is None
    log = proc.log_path.read_text()
    assert log.count("change refused") == 1 and "time_constant" in log
    pub.unregister()
    sub.unregister()


def test_ros1_node_does_not_subscribe_while_nobody_listens(ros_client, start_node):
    import rosgraph

    rospy = ros_client
    from sensor_msgs.msg import Image

    start_node("/cam_g", {"method": "identity"})
    master = rosgraph.Master("/clearwater_test_client")

    def node_subscribes() -> bool:
        subs = dict(master.getSystemState()[1])
        return "/cam_g/clearwater" in subs.get("/cam_g/image_raw", [])

    assert not node_subscribes()
    sub = rospy.Subscriber("/cam_g/image_enhanced", Image, lambda m: None, queue_size=1)
    deadline = time.monotonic() + 10
    while not node_subscribes() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert node_subscribes()
    sub.unregister()
    deadline = time.monotonic() + 10
    while node_subscribes() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not node_subscribes()


def test_ros1_node_compressed_output_and_camera_info_beside_a_remapped_image(ros_client, start_node):
    import cv2
    from sensor_msgs.msg import CameraInfo, CompressedImage, Image

    rospy = ros_client
    start_node(
        "/cam_h",
        {"method": "identity", "publish_compressed": True, "republish_camera_info": True},
        "image_enhanced:=/cam_h_out/image",
    )
    comp, info = _Collector(), _Collector()
    csub = rospy.Subscriber("/cam_h_out/image/compressed", CompressedImage, comp, queue_size=10)
    isub = rospy.Subscriber("/cam_h_out/camera_info", CameraInfo, info, queue_size=10)
    pub = rospy.Publisher("/cam_h/image_raw", Image, queue_size=10)
    ipub = rospy.Publisher("/cam_h/camera_info", CameraInfo, queue_size=10)
    deadline = time.monotonic() + 15
    while (
        min(
            pub.get_num_connections(),
            ipub.get_num_connections(),
            csub.get_num_connections(),
            isub.get_num_connections(),
        )
        == 0
        and time.monotonic() < deadline
    ):
        time.sleep(0.05)
    cam = CameraInfo(height=48, width=64, distortion_model="plumb_bob")
    cam.header.stamp = rospy.Time(7, 5)
    cam.header.frame_id = "cam_optical"
    ipub.publish(cam)
    frame = np.broadcast_to(np.linspace(20, 220, 64, dtype=np.uint8)[None, :, None], (48, 64, 3)).copy()
    msg = _image_msg(rospy, frame, stamp_ns=9 * 10**9)
    assert _send_and_collect(pub, comp, [msg])
    out = comp.msgs[0]
    assert _header_tuple(out.header) == _header_tuple(msg.header) and "jpeg" in out.format
    decoded = cv2.imdecode(np.frombuffer(out.data, np.uint8), cv2.IMREAD_COLOR)[:, :, ::-1]
    np.testing.assert_allclose(decoded.astype(float), frame.astype(float), atol=6)  # JPEG at quality 90
    assert info.wait_for(lambda m: len(m) >= 1)
    assert _header_tuple(info.msgs[0].header) == _header_tuple(cam.header)
    assert (info.msgs[0].width, info.msgs[0].distortion_model) == (64, "plumb_bob")
    for s in (csub, isub, pub, ipub):
        s.unregister()
