"""ROS 2 node of clearwater: ``image_raw`` -> ``image_enhanced`` in the camera's namespace.

A thin rclpy layer over :mod:`clearwater.ros.node_logic` (parameters, conversion,
smoothing, dropping, diagnostics) and :mod:`clearwater.ros.image_conv`, the same code
the ROS 1 node and the bag processor run::

    ros2 run clearwater_ros2 clearwater_node --ros-args -r __ns:=/camera -p method:=gray-world

- subscribes ``image_raw`` best effort, keep last 1 (accepts reliable and sensor-data
  publishers), only while an output has a subscriber;
- publishes ``image_enhanced`` (reliable, depth 1: rviz2 and ``ros2 bag record`` connect)
  with the input's header, and with ``publish_compressed`` ``image_enhanced/compressed``;
- declares ``method``, the node's parameters and the method's, with ranges; changes are
  validated (a refused change returns the reason) and take effect on the next frame;
- publishes ``/diagnostics`` at 1 Hz.

rclpy is imported inside :func:`main`, so :func:`descriptor_fields` is usable (and
tested) without ROS 2.
"""

from __future__ import annotations

import array
from collections.abc import Sequence
from typing import Any

from clearwater.methods import Param
from clearwater.ros.node_logic import Diagnostics, EnhancerCore, FrameWorker, parameter_specs, stamp_seconds

__all__ = ["descriptor_fields", "main"]

_WARN_PERIOD_S = 5.0


def descriptor_fields(spec: Param) -> dict[str, Any]:
    """The ``rcl_interfaces/ParameterDescriptor`` content of one parameter, as plain values.

    Returns ``description``, ``type`` (``bool``, ``integer``, ``double``, ``string``),
    ``range`` (``(from, to)`` or None: a ``floating_point_range`` / ``integer_range``)
    and ``additional_constraints`` (the valid choices of a string).
    """
    kind = {bool: "bool", int: "integer", float: "double", str: "string"}[spec.kind]
    rng = None
    if spec.kind in (int, float) and (spec.low is not None or spec.high is not None):
        lo = spec.low if spec.low is not None else (-(2**63) if spec.kind is int else -1e308)
        hi = spec.high if spec.high is not None else (2**63 - 1 if spec.kind is int else 1e308)
        rng = (spec.kind(lo), spec.kind(hi))
    extra = f"one of: {', '.join(spec.choices)}" if spec.choices else ""
    return {"description": spec.help, "type": kind, "range": rng, "additional_constraints": extra}


def _descriptor(spec: Param) -> Any:
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

    f = descriptor_fields(spec)
    d = ParameterDescriptor(description=f["description"], additional_constraints=f["additional_constraints"])
    if f["range"] is not None:
        lo, hi = f["range"]
        if spec.kind is int:
            d.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=0)]
        else:
            d.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi, step=0.0)]
    return d


def _make_node(rclpy: Any) -> Any:
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rcl_interfaces.msg import SetParametersResult
    from rclpy.node import Node
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import CompressedImage, Image

    sub_qos = QoSProfile(reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST, depth=1)
    pub_qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=1)

    class ClearwaterNode(Node):
        def __init__(self) -> None:
            super().__init__("clearwater")
            method = self.declare_parameter("method", "clearwater", _descriptor(parameter_specs("identity")[0])).value
            values = {"method": method}
            for spec in parameter_specs(method)[1:]:
                values[spec.name] = self.declare_parameter(spec.name, spec.default, _descriptor(spec)).value
            self.core = EnhancerCore(values)  # invalid start values raise: fail at launch
            self.diag = Diagnostics()
            self.worker = FrameWorker(
                self._publish_frame,
                wanted=self.wanted,
                warn=self.get_logger().warning,
                diag=self.diag,
                warn_period=_WARN_PERIOD_S,
            )
            self.pub = self.create_publisher(Image, "image_enhanced", pub_qos)
            self.pub_c = self.create_publisher(CompressedImage, "image_enhanced/compressed", pub_qos)
            self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 1)
            self.sub = None
            self.add_on_set_parameters_callback(self._on_set)
            self.create_timer(1.0, self._tick)
            self.worker.start()
            self._tick()

        def wanted(self) -> bool:
            return self.pub.get_subscription_count() > 0 or (
                self.core.values["publish_compressed"] and self.pub_c.get_subscription_count() > 0
            )

        def _on_set(self, params: Sequence[Any]) -> Any:
            try:
                self.core.update({p.name: p.value for p in params})
            except ValueError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            return SetParametersResult(successful=True)

        def _on_image(self, msg: Any) -> None:
            self.worker.offer(msg)

        def _publish_frame(self, msg: Any) -> None:
            out, rgb = self.core.process_image(msg, stamp_seconds(msg.header.stamp))
            data = array.array("B")
            data.frombytes(out.data)
            self.pub.publish(
                Image(
                    header=msg.header,
                    height=out.height,
                    width=out.width,
                    encoding=out.encoding,
                    is_bigendian=out.is_bigendian,
                    step=out.step,
                    data=data,
                )
            )
            if self.core.values["publish_compressed"] and self.pub_c.get_subscription_count() > 0:
                fmt, jpeg = self.core.compress(rgb)
                cdata = array.array("B")
                cdata.frombytes(jpeg)
                self.pub_c.publish(CompressedImage(header=msg.header, format=fmt, data=cdata))

        def _tick(self) -> None:
            for spec in self.core.specs:  # a new method's parameters appear once chosen
                if not self.has_parameter(spec.name):
                    self.declare_parameter(spec.name, self.core.values[spec.name], _descriptor(spec))
            want = self.wanted()
            if want and self.sub is None:
                self.sub = self.create_subscription(Image, "image_raw", self._on_image, sub_qos)
            elif not want and self.sub is not None:
                self.destroy_subscription(self.sub)
                self.sub = None
            rep = self.diag.report(method=self.core.method, subscribed=want)
            status = DiagnosticStatus(
                level=bytes([rep.level]),
                name=f"clearwater: {self.get_fully_qualified_name()}",
                message=rep.message,
                hardware_id=f"{self.get_namespace().rstrip('/')}/image_raw",
                values=[KeyValue(key=k, value=v) for k, v in rep.values],
            )
            arr = DiagnosticArray(status=[status])
            arr.header.stamp = self.get_clock().now().to_msg()
            self.pub_diag.publish(arr)

        def stop(self) -> None:
            self.worker.stop()

    return ClearwaterNode()


def main(args: Sequence[str] | None = None) -> None:
    """Entry point of ``ros2 run clearwater_ros2 clearwater_node``."""
    import rclpy

    from clearwater.ros._malloc import keep_large_buffers

    keep_large_buffers()  # this process is the node's own: reuse frame buffers
    rclpy.init(args=args)
    node = _make_node(rclpy)
    from clearwater._jit import announce_compiles

    announce_compiles(node.get_logger().info)  # a first run compiles (see `clearwater warmup`); say so
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.stop()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
