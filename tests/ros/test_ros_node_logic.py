"""The ROS-free node core: parameters, updates, enhancement, slot, diagnostics, throttle."""

from __future__ import annotations

import threading
from types import SimpleNamespace

import numpy as np
import pytest

import clearwater
from clearwater.methods import Method, Param
from clearwater.ros.node_logic import (
    NODE_PARAMS,
    Diagnostics,
    EnhancerCore,
    FrameSlot,
    FrameWorker,
    Throttle,
    enhanced_topic_for,
    parameter_specs,
    stamp_seconds,
)
from clearwater.stream import StreamEnhancer


def _gain_render(image, stats, *, gain):
    """Scale by ``gain`` / the smoothed mean (a method with a global statistic)."""
    scale = gain * 128.0 / max(float(stats["mean"][0]), 1.0)
    return np.clip(np.rint(image * scale), 0, 255).astype(np.uint8)


GAIN = Method(
    name="test-gain",
    summary="test method",
    citation="-",
    params=(Param("gain", 1.0, "gain", low=0.1, high=4.0),),
    render=_gain_render,
    estimate=lambda image, *, gain: {"mean": np.array([image.mean()])},
)


def _rgb8(rgb):
    h, w = rgb.shape[:2]
    return SimpleNamespace(height=h, width=w, encoding="rgb8", is_bigendian=0, step=w * 3, data=rgb.tobytes())


def test_parameter_specs_are_node_params_then_the_methods():
    specs = parameter_specs(GAIN)
    assert [p.name for p in specs] == [p.name for p in NODE_PARAMS] + ["gain"]
    with pytest.raises(ValueError, match="unknown method 'nope'"):
        parameter_specs("nope")


def test_core_rejects_invalid_start_values_naming_them():
    with pytest.raises(ValueError, match="time_constant.*>= 0.01"):
        EnhancerCore({"method": "identity", "time_constant": 0.0})
    with pytest.raises(ValueError, match="'method'"):
        EnhancerCore({"method": "no-such-method"})
    with pytest.raises(ValueError, match="gain.*<= 4.0"):
        EnhancerCore({"method": GAIN, "gain": 9.0})


def test_core_lists_unknown_names_as_ignored():
    core = EnhancerCore({"method": "identity", "republish_camera_info": True, "s1": 3.0})
    assert core.ignored == ["republish_camera_info", "s1"]


def test_core_process_image_equals_enhance_with_smoothing_off():
    rgb = np.random.default_rng(2).integers(0, 256, (6, 5, 3), dtype=np.uint8)
    core = EnhancerCore({"method": "identity", "smoothing": False})
    out, enhanced = core.process_image(_rgb8(rgb), 1.0)
    np.testing.assert_array_equal(out.data.reshape(6, 5, 3), clearwater.enhance(rgb, "identity"))
    np.testing.assert_array_equal(enhanced, rgb)


def test_method_parameter_update_keeps_smoothing_state_and_changes_output():
    frames = [np.full((4, 4, 3), v, np.uint8) for v in (60, 100, 100)]
    core = EnhancerCore({"method": GAIN, "time_constant": 0.5})
    ref = StreamEnhancer(GAIN, time_constant=0.5)
    for i, f in enumerate(frames[:2]):
        np.testing.assert_array_equal(core.enhance_rgb(f, i * 0.1), ref.process(f, i * 0.1))
    assert core.update({"gain": 2.0}) == {"gain": 2.0}
    ref.set_params(gain=2.0)
    np.testing.assert_array_equal(core.enhance_rgb(frames[2], 0.2), ref.process(frames[2], 0.2))


def test_invalid_update_changes_nothing():
    core = EnhancerCore({"method": GAIN, "gain": 1.5})
    before = dict(core.values)
    with pytest.raises(ValueError, match="gain"):
        core.update({"gain": 99.0, "smoothing": False})
    assert core.values == before


def test_method_change_starts_from_the_new_methods_defaults():
    core = EnhancerCore({"method": GAIN, "gain": 3.0, "jpeg_quality": 70})
    applied = core.update({"method": "identity", "gain": 3.0})
    assert applied == {"method": "identity"}
    assert "gain" not in core.values and core.values["jpeg_quality"] == 70
    core.update({"method": GAIN})
    assert core.values["gain"] == 1.0


def test_frame_slot_keeps_only_the_newest_and_counts_drops():
    slot = FrameSlot()
    assert slot.put(1) is False
    assert slot.put(2) is True and slot.put(3) is True
    assert slot.take(0) == 3 and slot.dropped == 2
    assert slot.take(0.01) is None
    got = []
    t = threading.Thread(target=lambda: got.append(slot.take(5)))
    t.start()
    slot.close()
    t.join(5)
    assert got == [None]


def test_diagnostics_rate_times_and_levels():
    d = Diagnostics()
    d.report(now=0.0)
    for i in range(10):
        d.on_received()
        d.on_processed(0.004 + 0.001 * (i % 2), now=0.1 * i + 0.05)
    rep = d.report(now=2.0, method="identity")
    vals = dict(rep.values)
    assert rep.level == 0
    assert vals["rate (Hz)"] == "5.00"
    assert vals["processing time mean (ms)"] == "4.50" and vals["processing time max (ms)"] == "5.00"
    assert vals["frames processed"] == "10" and vals["method"] == "identity"
    d.on_malformed()
    assert d.report(now=3.0).level == 1
    assert d.report(now=4.0).level == 0  # the warning covers the period it happened in


def test_diagnostics_count_sequence_gaps_as_dropped():
    d = Diagnostics()
    assert [d.on_sequence(s) for s in (5, 6, 9, 10, 1, 3)] == [0, 0, 2, 0, 0, 1]
    assert d.dropped == 3
    d.on_dropped(2)
    assert dict(d.report(now=1.0).values)["frames dropped"] == "5"


def test_throttle_lets_one_through_per_period_and_counts_the_rest():
    th = Throttle(5.0)
    assert th.ready(0.0) == (True, 0)
    assert th.ready(1.0) == (False, 0) and th.ready(4.9) == (False, 0)
    assert th.ready(5.0) == (True, 2)
    with pytest.raises(ValueError, match="period"):
        Throttle(0)


@pytest.mark.parametrize(
    "topic, expected",
    [
        ("/cam/image_raw", "/cam/image_enhanced"),
        ("/rov/front/image_raw/compressed", "/rov/front/image_enhanced/compressed"),
        ("image_raw", "image_enhanced"),
        ("/image_raw", "/image_enhanced"),
        ("/cam/image_rect", "/cam/image_rect_enhanced"),
        ("/rov/down/mono", "/rov/down/mono_enhanced"),
        ("/cam/image_color/compressed", "/cam/image_color_enhanced/compressed"),
        ("/cam/image_raw_left", "/cam/image_raw_left_enhanced"),
    ],
)
def test_enhanced_topic_for_follows_image_transport_names(topic, expected):
    assert enhanced_topic_for(topic) == expected


def test_stamp_seconds_reads_ros1_and_ros2_stamps():
    assert stamp_seconds(SimpleNamespace(sec=3, nanosec=500_000_000)) == 3.5
    assert stamp_seconds(SimpleNamespace(secs=2, nsecs=250_000_000)) == 2.25


def _wait(pred, timeout=5.0):
    import time

    deadline = time.monotonic() + timeout
    while not pred() and time.monotonic() < deadline:
        time.sleep(0.005)
    return pred()


def test_frame_worker_handles_newest_skips_idle_and_survives_errors():
    from clearwater.ros.image_conv import MalformedImage

    handled, warnings, wanted = [], [], [True]
    gate, entered = threading.Event(), threading.Event()

    def handle(msg):
        entered.set()
        gate.wait(5)
        if msg == "bad":
            raise MalformedImage("image encoding 'x' is not supported", kind="unsupported encoding")
        if msg == "boom":
            raise RuntimeError("method failed")
        handled.append(msg)

    worker = FrameWorker(handle, wanted=lambda: wanted[0], warn=warnings.append, warn_period=60.0).start()
    try:
        worker.offer(1)  # taken at once, blocks on the gate
        assert entered.wait(5)
        worker.offer(2)
        worker.offer(3)  # replaces 2: dropped
        gate.set()
        assert _wait(lambda: handled == [1, 3])
        assert worker.diag.dropped == 1 and worker.diag.processed == 2
        worker.offer("bad")
        assert _wait(lambda: worker.diag.malformed == 1)
        worker.offer("boom")
        assert _wait(lambda: worker.diag.malformed == 2)
        assert warnings == [
            "clearwater: skipping a malformed frame (unsupported encoding): image encoding 'x' is not supported",
            "clearwater: skipping a frame that failed (RuntimeError): method failed",
        ]
        wanted[0] = False
        worker.offer(4)
        assert _wait(lambda: worker.diag.idle == 1)
        wanted[0] = True
        worker.offer(5)
        assert _wait(lambda: handled == [1, 3, 5])
    finally:
        worker.stop()
    assert not worker._thread.is_alive()


def _malformed_messages() -> dict[str, SimpleNamespace]:
    """One message per kind of fault, keyed by the kind the converter names."""
    ok = dict(height=2, width=3, encoding="rgb8", is_bigendian=0, step=9, data=bytes(18))
    msg = lambda **kw: SimpleNamespace(**{**ok, **kw})  # noqa: E731
    missing = SimpleNamespace(**{k: v for k, v in ok.items() if k != "step"})
    return {
        "unsupported encoding": msg(encoding="yuv9"),
        "empty size": msg(height=0, data=b""),
        "short step": msg(step=4),
        "data not bytes": msg(data=12345),
        "wrong data size": msg(data=bytes(17)),
        "missing field": missing,
        "field not a number": msg(width="three"),
        "compressed does not decode": SimpleNamespace(format="jpeg", data=b"\xff\xd8 not a jpeg"),
    }


def _image_or_compressed(core: EnhancerCore):
    def handle(msg):
        if hasattr(msg, "format"):
            core.process_compressed(msg, 0.0)
        else:
            core.process_image(msg, 0.0)

    return handle


def test_converter_names_the_kind_of_each_fault():
    from clearwater.ros.image_conv import MalformedImage

    core = EnhancerCore({"method": "identity"})
    handle = _image_or_compressed(core)
    for kind, msg in _malformed_messages().items():
        with pytest.raises(MalformedImage) as info:
            handle(msg)
        assert info.value.kind == kind, str(info.value)


def test_eight_kinds_of_fault_in_a_second_give_eight_lines_each_naming_its_kind():
    warnings = []
    core = EnhancerCore({"method": "identity"})
    worker = FrameWorker(_image_or_compressed(core), wanted=lambda: True, warn=warnings.append, warn_period=5.0).start()
    try:
        kinds = _malformed_messages()
        for n, msg in enumerate(kinds.values(), start=1):
            worker.offer(msg)
            assert _wait(lambda n=n: worker.diag.malformed == n)
        assert len(warnings) == 8
        for kind, line in zip(kinds, warnings, strict=True):
            assert f"malformed frame ({kind})" in line and "suppressed" not in line
        for n in range(9, 14):  # five more of one kind: throttled
            worker.offer(kinds["short step"])
            assert _wait(lambda n=n: worker.diag.malformed == n)
        assert len(warnings) == 8
    finally:
        worker.stop()


def test_kind_throttle_keeps_each_kind_apart_and_names_it_in_the_summary():
    from clearwater.ros.node_logic import KindThrottle

    th = KindThrottle(5.0)
    assert th.message("short step", "a", now=0.0) == "a"
    assert th.message("wrong data size", "b", now=0.5) == "b"  # another kind is not held back
    assert th.message("short step", "c", now=1.0) is None
    assert th.message("short step", "d", now=2.0) is None
    assert th.message("wrong data size", "w", now=1.5) is None
    assert th.message("wrong data size", "e", now=5.6) == "e (1 more 'wrong data size' warning suppressed)"
    assert th.message("short step", "f", now=5.0) == "f (2 more 'short step' warnings suppressed)"
    assert th.message("short step", "g", now=10.0) == "g"
    with pytest.raises(ValueError, match="period"):
        KindThrottle(-1)
