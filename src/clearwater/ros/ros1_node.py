"""ROS 1 node: enhance a camera's ``image_raw`` into ``image_enhanced``.

Run it in the camera's namespace (``ROS_NAMESPACE=/camera clearwater-ros1`` or
``<node ns="camera">`` in a launch file)::

    clearwater-ros1 _method:=gray-world _publish_compressed:=true
    python -m clearwater.ros.ros1_node image_raw:=/other/image

Topics (relative, so remappable):

- subscribes ``image_raw`` (``sensor_msgs/Image``), ``queue_size=1`` and a 16 MiB
  ``buff_size`` so it always works on the newest frame; only while someone subscribes
  to an output (no work, no traffic otherwise);
- publishes ``image_enhanced`` (same header, same encoding; see
  :mod:`clearwater.ros.image_conv`) and, with ``~publish_compressed``,
  ``image_enhanced/compressed`` (JPEG; it follows a remapped ``image_enhanced``);
- with ``~republish_camera_info``, subscribes ``camera_info`` and republishes it
  unchanged beside the output image (``<namespace of image_enhanced>/camera_info``),
  for when ``image_enhanced`` is remapped into another namespace;
- ``/diagnostics`` at 1 Hz: rate, processing time, dropped and malformed frames.

Parameters: ``~method`` and the method's own parameters (``clearwater methods``), and
the node's (:data:`clearwater.ros.node_logic.NODE_PARAMS`). They can be changed at run
time with dynamic_reconfigure (``rosrun rqt_reconfigure rqt_reconfigure``, or
``dynparam set``) and are also re-read from the parameter server every second
(``rosparam set ~gray_world/...``). The node logic is in
:mod:`clearwater.ros.node_logic`; this module only talks to rospy.
"""

from __future__ import annotations

import io
import struct
import sys
import threading
import types
from collections.abc import Sequence
from typing import Any

from ..methods import Param
from ._malloc import keep_large_buffers
from ._rospy import import_rospy
from .node_logic import Diagnostics, EnhancerCore, FrameWorker, KindThrottle

__all__ = ["main", "Ros1Node", "reconfigure_type", "keep_header", "view_image_data"]

#: rospy's per-connection receive buffer: large enough for a 1080p frame, see ROS.md.
BUFF_SIZE = 2**24
#: Node-only parameters that are not part of the enhancement (read at start).
REPUBLISH_CAMERA_INFO = "republish_camera_info"
_WARN_PERIOD_S = 5.0
#: The little-endian uint32 length before an array on the ROS 1 wire.
_LENGTH = struct.Struct("<I")


def reconfigure_type(specs: Sequence[Param], values: dict | None = None) -> types.SimpleNamespace:
    """A dynamic_reconfigure configuration type built at run time from parameter specs.

    dynamic_reconfigure's ``Server`` reads only ``config_description``, ``defaults``,
    ``min``, ``max``, ``level`` and ``type`` from the generated ``*Config`` module; this
    builds the same fields, so no catkin code generation is needed.
    """
    kinds = {bool: "bool", int: "int", float: "double", str: "str"}
    params = []
    for i, p in enumerate(specs):
        kind = kinds[p.kind]
        if p.kind is bool:
            lo, hi = False, True
        elif p.kind is str:
            lo, hi = "", ""
        else:
            lo = p.kind(p.low) if p.low is not None else (-(2**31) if p.kind is int else -float("inf"))
            hi = p.kind(p.high) if p.high is not None else (2**31 - 1 if p.kind is int else float("inf"))
        edit = ""
        if p.choices:
            enum = [
                {
                    "name": c.replace("-", "_"),
                    "type": "str",
                    "value": c,
                    "description": c,
                    "srcline": 0,
                    "srcfile": "",
                    "ctype": "std::string",
                    "cconsttype": "const char * const",
                }
                for c in p.choices
            ]
            edit = repr({"enum": enum, "enum_description": p.help})
        default = p.kind(values.get(p.name, p.default))
        params.append(
            {
                "name": p.name,
                "type": kind,
                "default": default,
                "level": 1 << min(i, 30),
                "description": p.help,
                "min": lo,
                "max": hi,
                "srcline": 0,
                "srcfile": "clearwater",
                "edit_method": edit,
                "ctype": kind,
                "cconsttype": f"const {kind}",
            }
        )
    group = {
        "name": "Default",
        "type": "",
        "state": True,
        "cstate": "true",
        "id": 0,
        "parent": 0,
        "parameters": params,
        "groups": [],
        "srcline": 0,
        "srcfile": "clearwater",
        "class": "DEFAULT",
        "parentclass": "",
        "parentname": "Default",
        "field": "default",
        "upper": "DEFAULT",
        "lower": "groups",
    }
    all_level = 0
    for q in params:
        all_level |= q["level"]
    return types.SimpleNamespace(
        config_description=group,
        defaults={q["name"]: q["default"] for q in params},
        min={q["name"]: q["min"] for q in params},
        max={q["name"]: q["max"] for q in params},
        level={q["name"]: q["level"] for q in params},
        type={q["name"]: q["type"] for q in params},
        all_level=all_level,
    )


def keep_header(msg_class: type, *, buffer_data: bool = False) -> type:
    """The message class, marked so rospy's publisher leaves ``header.seq`` alone.

    rospy overwrites ``header.seq`` of every message it publishes with the publisher's
    own counter (``rospy.msg.serialize_message``) for classes whose ``_has_header`` is
    true. The subclass has the same type name, md5sum and wire format, so subscribers
    see ``sensor_msgs/Image`` as usual, with the input's header copied unchanged.

    With ``buffer_data`` (for ``Image`` and ``CompressedImage``, whose last field is
    ``uint8[] data``), ``data`` may also be any C-contiguous buffer (a numpy array) and
    is written into rospy's buffer straight from it: genpy's own ``serialize`` takes
    only ``bytes`` and copies them once more through ``struct.pack``, so a 1080p frame
    cost two extra 6 MB copies (``tobytes`` and the pack) on the way out.
    """
    attrs: dict[str, Any] = {"_has_header": False}  # no __slots__ here: genpy reads them for fields
    if buffer_data:
        parent_serialize = msg_class.serialize

        def serialize(self: Any, buff: Any) -> None:
            data = self.data
            if isinstance(data, (bytes, list, tuple)):  # what genpy handles itself
                parent_serialize(self, buff)
                return
            view = memoryview(data).cast("B")
            self.data = b""
            try:
                parent_serialize(self, buff)  # every field, ending with the empty data's length
            finally:
                self.data = data
            buff.seek(-4, io.SEEK_CUR)
            buff.write(_LENGTH.pack(view.nbytes))
            buff.write(view)

        attrs["serialize"] = serialize
    return type(msg_class.__name__, (msg_class,), attrs)


def view_image_data(msg_class: type) -> type:
    """``sensor_msgs/Image`` whose deserialised ``data`` is a view into the received bytes.

    genpy's ``deserialize`` copies the pixels out of the message buffer
    (``self.data = str[start:end]``: 6 MB a 1080p frame, in rospy's receive thread
    before the callback). This subclass lets genpy parse every field from the short
    part before the pixels (with an empty ``data``), then points ``data`` at the pixels
    with a ``memoryview``, which :func:`clearwater.ros.image_conv.decode_image` reads like
    bytes. Same type name and md5sum, so it subscribes like the parent class.
    """
    parent_deserialize = msg_class.deserialize

    def deserialize(self: Any, buf: Any) -> Any:
        view = memoryview(buf)
        try:
            (n_frame,) = _LENGTH.unpack_from(view, 12)  # after header.seq, stamp.secs, stamp.nsecs
            (n_enc,) = _LENGTH.unpack_from(view, 16 + n_frame + 8)  # after frame_id, height, width
            at = 16 + n_frame + 8 + 4 + n_enc + 5  # after encoding, is_bigendian, step: data's length
            (n_data,) = _LENGTH.unpack_from(view, at)
        except struct.error:  # too short to hold the fields: genpy reports it as it always does
            return parent_deserialize(self, buf)
        parent_deserialize(self, bytes(view[:at]) + _LENGTH.pack(0))
        self.data = view[at + 4 : at + 4 + n_data]
        return self

    return type(msg_class.__name__, (msg_class,), {"deserialize": deserialize})


class Ros1Node:
    """The rospy side of the node: topics, parameters, worker thread, diagnostics."""

    def __init__(self, rospy: Any) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from sensor_msgs.msg import CameraInfo, CompressedImage, Image

        self.rospy = rospy
        self._Image, self._CameraInfo = view_image_data(Image), CameraInfo  # inputs
        self._ImageOut = keep_header(Image, buffer_data=True)
        self._CompressedOut = keep_header(CompressedImage, buffer_data=True)
        self._CameraInfoOut = keep_header(CameraInfo)
        self._DiagnosticArray = DiagnosticArray
        private = rospy.get_param("~", {})
        self.core = EnhancerCore(private)  # invalid start values raise: fail at load time
        self.republish_info = bool(private.get(REPUBLISH_CAMERA_INFO, False))
        unknown = [k for k in self.core.ignored if k != REPUBLISH_CAMERA_INFO]
        if unknown:
            rospy.logwarn(
                "clearwater: ignoring private parameters %s (not parameters of method %r or of the node)",
                unknown,
                self.core.method,
            )
        self.diag = Diagnostics()
        self.worker = FrameWorker(
            self._enhance_and_publish,
            wanted=self.wanted,
            warn=rospy.logwarn,
            diag=self.diag,
            warn_period=_WARN_PERIOD_S,
        )
        self._warn = KindThrottle(_WARN_PERIOD_S)
        self._sub_lock = threading.Lock()
        self._sub = None
        self._info_sub = None
        self._dyn = None
        self._dyn_method = None
        self._refused: dict = {}
        self._running = True

        listener = _Listener(self)
        self.pub = rospy.Publisher("image_enhanced", self._ImageOut, queue_size=1, subscriber_listener=listener)
        # beside the (possibly remapped) image topic, as image_transport names it
        self.pub_c = rospy.Publisher(
            rospy.resolve_name("image_enhanced") + "/compressed",
            self._CompressedOut,
            queue_size=1,
            subscriber_listener=listener,
        )
        self.pub_info = None
        if self.republish_info:
            out_ns = rospy.resolve_name("image_enhanced").rsplit("/", 1)[0]
            info_out = f"{out_ns}/camera_info"
            if info_out == rospy.resolve_name("camera_info"):
                rospy.logwarn(
                    "clearwater: ~republish_camera_info ignored: %s is already beside image_enhanced", info_out
                )
            else:
                self.pub_info = rospy.Publisher(info_out, self._CameraInfoOut, queue_size=1, latch=True)
                self._info_sub = rospy.Subscriber("camera_info", CameraInfo, self._on_info, queue_size=1)
        self.pub_diag = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=1)
        self._start_reconfigure()
        self.worker.start()
        self._timer = rospy.Timer(rospy.Duration(1.0), self._tick)
        self.update_subscription()
        rospy.loginfo(
            "clearwater: %s -> %s with method %r",
            rospy.resolve_name("image_raw"),
            rospy.resolve_name("image_enhanced"),
            self.core.method,
        )

    # -- subscription only while someone listens ------------------------------------
    def wanted(self) -> bool:
        """True while an output has a subscriber (the compressed one only when enabled)."""
        if self.pub.get_num_connections() > 0:
            return True
        return bool(self.core.values["publish_compressed"]) and self.pub_c.get_num_connections() > 0

    def update_subscription(self) -> None:
        with self._sub_lock:
            want = self._running and self.wanted()
            if want and self._sub is None:
                self._sub = self.rospy.Subscriber(
                    "image_raw", self._Image, self._on_image, queue_size=1, buff_size=BUFF_SIZE
                )
            elif not want and self._sub is not None:
                self._sub.unregister()
                self._sub = None

    # -- callbacks -------------------------------------------------------------------
    def _on_image(self, msg: Any) -> None:
        self.diag.on_sequence(msg.header.seq)
        self.worker.offer(msg)

    def _on_info(self, msg: Any) -> None:
        if self.pub_info is not None and self.pub_info.get_num_connections() > 0:
            out = self._CameraInfoOut()
            for slot in msg.__slots__:
                setattr(out, slot, getattr(msg, slot))
            self.pub_info.publish(out)

    def _enhance_and_publish(self, msg: Any) -> None:
        out, rgb = self.core.process_image(msg, msg.header.stamp.to_sec())
        img = self._ImageOut(
            header=msg.header,
            height=out.height,
            width=out.width,
            encoding=out.encoding,
            is_bigendian=out.is_bigendian,
            step=out.step,
            data=out.data,
        )
        self.pub.publish(img)
        if self.core.values["publish_compressed"] and self.pub_c.get_num_connections() > 0:
            fmt, data = self.core.compress(rgb)
            self.pub_c.publish(self._CompressedOut(header=msg.header, format=fmt, data=data))

    def _warn_throttled(self, kind: str, text: str) -> None:
        line = self._warn.message(kind, text)
        if line is not None:
            self.rospy.logwarn(line)

    # -- parameters ------------------------------------------------------------------
    def _start_reconfigure(self) -> None:
        try:
            from dynamic_reconfigure.server import Server
        except ImportError:
            self.rospy.logwarn("clearwater: dynamic_reconfigure not found; parameters are re-read every second only")
            return
        if self._dyn is not None:
            self._dyn.set_service.shutdown("method changed")
        self._dyn_method = self.core.method
        self._dyn = Server(reconfigure_type(self.core.specs, self.core.values), self._on_reconfigure)

    def _on_reconfigure(self, config: Any, level: int) -> Any:
        names = [p.name for p in self.core.specs]
        changes = {k: config[k] for k in names if k in config}
        self._apply(changes, "dynamic_reconfigure")
        for k in names:
            if k in self.core.values:
                config[k] = self.core.values[k]
        return config

    def _apply(self, changes: dict, source: str) -> bool:
        try:
            applied = self.core.update(changes)
        except ValueError as exc:
            self.rospy.logwarn("clearwater: %s change refused, keeping the current values: %s", source, exc)
            return False
        if applied:
            self.rospy.loginfo("clearwater: %s set %s", source, applied)
        return True

    def _poll_params(self) -> None:
        try:
            private = self.rospy.get_param("~", {})
        except Exception as exc:  # master briefly unreachable
            self._warn_throttled("parameter server", f"clearwater: cannot read private parameters: {exc}")
            return
        names = {p.name for p in self.core.specs}
        if private.get("method", self.core.method) != self.core.method:
            names = set(private)  # the new method's parameters come with it
        changes = {k: v for k, v in private.items() if k in names and self.core.values.get(k) != v}
        if changes and changes != self._refused:  # a refused value is reported once, not every second
            self._refused = {} if self._apply(changes, "parameter server") else changes

    def _tick(self, event: Any = None) -> None:
        self._poll_params()
        if self._dyn is not None and self._dyn_method != self.core.method:
            self._start_reconfigure()
        self.update_subscription()
        self.publish_diagnostics()

    def publish_diagnostics(self) -> None:
        from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

        rep = self.diag.report(method=self.core.method, subscribed=self.wanted())
        status = DiagnosticStatus(
            level=rep.level,
            name=f"clearwater: {self.rospy.get_name()}",
            message=rep.message,
            hardware_id=self.rospy.resolve_name("image_raw"),
            values=[KeyValue(key=k, value=v) for k, v in rep.values],
        )
        arr = self._DiagnosticArray(status=[status])
        arr.header.stamp = self.rospy.Time.now()
        self.pub_diag.publish(arr)

    def shutdown(self) -> None:
        self._running = False
        self.worker.stop()
        self._timer.shutdown()
        with self._sub_lock:
            if self._sub is not None:
                self._sub.unregister()
                self._sub = None


class _Listener:
    """rospy ``SubscribeListener``: (un)subscribe the input as outputs gain/lose peers."""

    def __init__(self, node: Ros1Node) -> None:
        self.node = node

    def peer_subscribe(self, topic_name: str, topic_publish: Any, peer_publish: Any) -> None:
        self.node.update_subscription()

    def peer_unsubscribe(self, topic_name: str, num_peers: int) -> None:
        self.node.update_subscription()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``clearwater-ros1`` and ``python -m clearwater.ros.ros1_node``."""
    argv = list(sys.argv if argv is None else argv)
    try:
        rospy = import_rospy()
    except ImportError as exc:
        print(f"clearwater-ros1: {exc}", file=sys.stderr)
        return 2
    keep_large_buffers()  # this process is the node's own: reuse frame buffers (see _malloc)
    rospy.init_node("clearwater", argv=argv)
    from .._jit import announce_compiles

    announce_compiles(lambda line: rospy.loginfo("clearwater: %s", line))  # a first run compiles; say so
    try:
        node = Ros1Node(rospy)
    except (ValueError, ImportError) as exc:  # a bad parameter, or a method that cannot load
        rospy.logfatal("clearwater: %s", exc)
        print(f"clearwater-ros1: {exc}", file=sys.stderr)
        return 2
    rospy.on_shutdown(node.shutdown)
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
