"""The method registry, parameter declarations and the public enhance() contract."""

from __future__ import annotations

import numpy as np
import pytest

import clearwater
from clearwater.methods import get_method, method_names
from clearwater.methods.registry import Param


def test_unknown_method_lists_valid_names_and_close_match():
    with pytest.raises(ValueError, match=r"unknown method 'rajesh2091'.*valid:.*identity.*Did you mean 'rajesh2019'"):
        get_method("rajesh2091")


def test_enhance_unknown_parameter_names_the_valid_ones():
    with pytest.raises(ValueError, match=r"no parameter 'gamma'"):
        clearwater.enhance(np.zeros((4, 4, 3), np.uint8), method="identity", gamma=2)


def test_registry_modules_define_the_names_they_are_listed_under():
    for name in method_names():
        try:
            method = get_method(name)
        except ModuleNotFoundError as exc:  # a method still being written is reported, not hidden
            pytest.fail(f"method {name!r} is registered but its module is missing: {exc}")
        assert method.name == name
        assert method.summary and method.citation


@pytest.mark.parametrize("dtype", [np.uint8, np.float32, np.float64])
@pytest.mark.parametrize("shape", [(5, 7, 3), (5, 7)])
def test_identity_keeps_dtype_shape_and_values(dtype, shape):
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, shape).astype(np.uint8)
    if dtype is not np.uint8:
        img = (img / 255.0).astype(dtype)
    out = clearwater.enhance(img, method="identity")
    assert out.dtype == img.dtype and out.shape == img.shape
    np.testing.assert_allclose(out, img, atol=1e-7)


def test_enhance_rejects_out_of_range_float_and_bad_shapes():
    with pytest.raises(ValueError, match="0..1"):
        clearwater.enhance(np.full((2, 2, 3), 2.0, np.float32), method="identity")
    with pytest.raises(ValueError, match=r"shape \(H, W, 3\)"):
        clearwater.enhance(np.zeros((2, 2, 4), np.uint8), method="identity")
    with pytest.raises(ValueError, match="dtype int64"):  # as enhance's docstring says: a bad image
        clearwater.enhance(np.zeros((2, 2, 3), np.int64), method="identity")


def test_param_parse_and_check_name_the_parameter():
    p = Param("omega", 0.95, "haze kept", low=0.0, high=1.0)
    assert p.parse("0.5") == 0.5
    with pytest.raises(ValueError, match=r"'omega': must be <= 1.0"):
        p.parse("1.5")
    with pytest.raises(ValueError, match=r"'omega': expected float"):
        p.parse("lots")
    b = Param("balance", False, "final balance", kind=bool)
    assert b.parse("yes") is True and b.parse("off") is False
    c = Param("white", "gray-world", "white", kind=str, choices=("gray-world", "white-patch"))
    with pytest.raises(ValueError, match="Did you mean 'white-patch'"):
        c.check("white-pach")
    i = Param("patch", 15, "patch size", kind=int, low=1)
    assert i.check(7.0) == 7
    with pytest.raises(ValueError, match="expected an integer"):
        i.check(7.5)


def test_parse_overrides_rejects_malformed_pairs():
    m = get_method("identity")
    with pytest.raises(ValueError, match="KEY=VALUE"):
        m.parse_overrides(["nonsense"])
    with pytest.raises(ValueError, match="takes no parameters"):
        m.parse_overrides(["a=1"])


def _scale_method(**extra):
    """A method defined by (statistics, apply): each channel scaled by ``gain / (2 mean)``."""
    from clearwater.methods.registry import Method

    seen: dict = {}

    def statistics(x, *, floor):
        seen["statistics"] = (x.dtype, floor)
        return {"mean": np.maximum(x.reshape(-1, 3).mean(axis=0), floor)}

    def apply(x, stats, *, gain):
        seen["apply"] = (x.dtype, gain)
        return np.clip(x * (gain * 0.5 / stats["mean"]), 0.0, 1.0)

    params = (Param("floor", 0.01, "smallest mean", low=0.0, high=1.0), Param("gain", 1.0, "gain", low=0.0, high=4.0))
    method = Method.from_statistics(
        name="scale",
        summary="s",
        citation="c",
        params=params,
        family="test",
        statistics=statistics,
        apply=apply,
        uses=("gain",),
        **extra,
    )
    return method, seen


def test_from_statistics_builds_the_float_paths_from_one_definition():
    method, seen = _scale_method()
    frame = np.random.default_rng(3).integers(1, 256, (9, 7, 3), dtype=np.uint8)
    p = method.defaults()
    stats = method.estimate(frame, **p)
    assert seen["statistics"] == (np.float32, 0.01)  # a float32 copy, and only the statistics' parameters
    x32 = frame.astype(np.float32) / np.float32(255.0)
    np.testing.assert_array_equal(stats["mean"], np.maximum(x32.reshape(-1, 3).mean(axis=0), 0.01))
    out = method.render(frame, stats, **p)
    assert seen["apply"] == (np.float32, 1.0) and out.dtype == np.uint8
    np.testing.assert_array_equal(out, np.clip(np.rint(np.clip(x32 * (0.5 / stats["mean"]), 0, 1) * 255.0), 0, 255))
    x = frame / 255.0
    ref = method.reference(x, **p)
    assert seen["statistics"][0] == np.float64 and seen["apply"] == (np.float64, 1.0)
    np.testing.assert_array_equal(ref, np.clip(x * (0.5 / np.maximum(x.reshape(-1, 3).mean(axis=0), 0.01)), 0, 1))


def test_from_statistics_with_tables_estimates_on_the_frame_and_looks_up():
    from clearwater.ops.channel_lut import affine_luts, apply_channel_luts

    method, seen = _scale_method(luts=lambda stats, *, gain: affine_luts(gain=gain * 100.0 / stats["mean"]))
    frame = np.random.default_rng(4).integers(1, 256, (9, 7, 3), dtype=np.uint8)
    p = method.resolve({"gain": 2.0})
    stats = method.estimate(frame, **p)
    assert seen["statistics"] == (np.uint8, 0.01)  # the uint8 frame itself
    np.testing.assert_array_equal(stats["mean"], frame.reshape(-1, 3).mean(axis=0))
    np.testing.assert_array_equal(
        method.render(frame, stats, **p), apply_channel_luts(frame, affine_luts(gain=200.0 / stats["mean"]))
    )


def test_from_statistics_rejects_uses_that_name_no_parameter():
    from clearwater.methods.registry import Method

    with pytest.raises(ValueError, match=r"uses names 'gian'.*parameters: gain"):
        Method.from_statistics(
            name="scale",
            summary="s",
            citation="c",
            params=(Param("gain", 1.0, "gain"),),
            family="test",
            statistics=lambda x: {},
            apply=lambda x, stats, *, gain: x,
            uses=("gian",),
        )
