"""The thesis methods: fast path vs float64 reference on real images, stats, params."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import clearwater
from clearwater.io.image import read_image
from clearwater.methods import get_method
from clearwater.methods.rajesh2019 import THESIS_CLAHE_CLIP_OPENCV, grid_factor, grid_patch
from clearwater.metrics import psnr

MIN_PSNR_DB = 40.0


def _pick(datasets: Path, folder: str, n: int) -> list[Path]:
    files = sorted(p for p in (datasets / folder).iterdir() if p.suffix.lower() in {".jpg", ".jpeg", ".png"})
    if len(files) < n:
        pytest.skip(f"{folder} holds {len(files)} images, need {n}")
    step = len(files) // n
    return files[::step][:n]


@pytest.fixture(scope="module")
def real_images(datasets):
    paths = (
        _pick(datasets, "uieb_challenging60/raw", 2)
        + _pick(datasets, "lsui_test_sample/raw", 2)
        + _pick(datasets, "oceandark_lowlight/raw", 2)
    )
    return [(p.parent.parent.name + "/" + p.name, read_image(p)) for p in paths]


def _fast_vs_reference(method: str, image: np.ndarray, **params) -> float:
    fast = clearwater.enhance(image, method=method, **params)
    ref = clearwater.enhance(image, method=method, reference=True, **params)
    assert fast.shape == ref.shape == image.shape and fast.dtype == ref.dtype == np.uint8
    return psnr(fast, ref)


def test_rajesh2019_fast_path_within_40db_of_reference_on_real_images(real_images):
    scores = {name: _fast_vs_reference("rajesh2019", img) for name, img in real_images}
    low = {k: round(v, 2) for k, v in scores.items() if v < MIN_PSNR_DB}
    assert not low, f"PSNR below {MIN_PSNR_DB} dB: {low} (all: {scores})"


def test_rajesh2019_coarse_grid_of_1080p_still_within_40db(real_images):
    # At 1080p the automatic grid is 8; check that grid on the 720p OceanDark frames,
    # where it is half as fine again relative to the frame (1080p would take 12)
    for name, img in real_images:
        if name.startswith("oceandark"):
            assert _fast_vs_reference("rajesh2019", img, grid=8) >= MIN_PSNR_DB, name


@pytest.mark.parametrize("method", ["rajesh2019", "rajesh2019-clahe", "dcp"])
def test_large_high_contrast_frames_within_40db(datasets, method):
    # colour charts above water, up to 2208x1474 (grid 5): bright, A = 1, sharp edges
    # within each grid cell. With block means alone as the guide's statistics the grid
    # guided filter missed the variance inside the cells and rajesh2019 fell to
    # 39.7 dB, rajesh2019-clahe to 36.7 on one of them
    for path in _pick(datasets, "colorboard_lcm/color_board_above_water", 4):
        score = _fast_vs_reference(method, read_image(path))
        assert score >= MIN_PSNR_DB, f"{method} on {path.name}: {score:.2f} dB"


@pytest.mark.parametrize("method", ["rajesh2019-clahe", "colour-correction"])
def test_other_thesis_methods_within_40db_of_reference(real_images, method):
    for name, img in real_images[::2]:
        score = _fast_vs_reference(method, img)
        assert score >= MIN_PSNR_DB, f"{method} on {name}: {score:.2f} dB"


def test_options_keep_fast_path_within_40db(real_images):
    name, img = real_images[2]
    for params in ({"white": "percentile", "cat": "cat02"}, {"balance": True, "clip_percent": 0.5}):
        assert _fast_vs_reference("rajesh2019", img, **params) >= MIN_PSNR_DB, (name, params)


def test_estimate_returns_the_global_statistics():
    m = get_method("rajesh2019")
    img = np.random.default_rng(0).integers(30, 220, (64, 80, 3), dtype=np.uint8)
    stats = m.estimate(img, **m.defaults())
    assert set(stats) == {"low", "high", "atmospheric", "white"}
    for v in stats.values():
        assert v.shape == (3,) and np.all(np.isfinite(v))
    np.testing.assert_allclose(stats["low"] * 255, img.reshape(-1, 3).min(0))
    np.testing.assert_allclose(stats["high"] * 255, img.reshape(-1, 3).max(0))


def test_render_uses_the_given_statistics():
    m = get_method("rajesh2019")
    p = m.defaults()
    img = np.random.default_rng(1).integers(30, 220, (48, 64, 3), dtype=np.uint8)
    stats = m.estimate(img, **p)
    base = m.render(img, stats, **p)
    np.testing.assert_array_equal(m.render(img, stats, **p), base)
    warm = dict(stats, white=stats["white"] * np.array([1.3, 1.0, 0.7]))
    assert np.abs(m.render(img, warm, **p).astype(int) - base).mean() > 1.0


def test_colour_correction_neutralises_a_cast():
    rng = np.random.default_rng(2)
    grey = rng.uniform(0.2, 0.8, (40, 40, 1)) * np.ones(3)
    cast = np.clip(grey * np.array([0.5, 0.9, 1.0]), 0, 1)
    out = clearwater.enhance(cast, method="colour-correction", reference=True)
    spread_in = np.ptp(cast.reshape(-1, 3).mean(0))
    spread_out = np.ptp(out.reshape(-1, 3).mean(0))
    assert spread_out < 0.25 * spread_in


@pytest.mark.parametrize("method", ["rajesh2019", "rajesh2019-clahe", "colour-correction", "dcp"])
@pytest.mark.parametrize("shape", [(1, 1, 3), (5, 3, 3), (17, 9)])
def test_tiny_and_gray_images_work_in_both_paths(method, shape):
    img = np.random.default_rng(3).integers(0, 256, shape, dtype=np.uint8)
    for reference in (False, True):
        out = clearwater.enhance(img, method=method, reference=reference)
        assert out.shape == img.shape and out.dtype == np.uint8


def test_black_frame_is_finite():
    out = clearwater.enhance(np.zeros((32, 32, 3), np.uint8), method="rajesh2019")
    assert out.dtype == np.uint8


def test_params_declared_with_defaults_in_range():
    for name in ("rajesh2019", "rajesh2019-clahe", "colour-correction"):
        m = get_method(name)
        assert m.reference is not None and m.citation
        for prm in m.params:
            assert prm.check(prm.default) == prm.default, (name, prm.name)


def test_unknown_parameter_lists_valid_ones():
    with pytest.raises(ValueError, match="has no parameter 'omga'.*omega"):
        clearwater.enhance(np.zeros((4, 4, 3), np.uint8), method="rajesh2019", omga=0.9)
    with pytest.raises(ValueError, match="parameter 'cat'"):
        clearwater.enhance(np.zeros((4, 4, 3), np.uint8), method="rajesh2019", cat="vonkries")


def test_thesis_clahe_clip_on_opencv_scale():
    np.testing.assert_allclose(THESIS_CLAHE_CLIP_OPENCV, 1 + 0.53 * 255)


def test_grid_rules():
    assert [grid_factor(h) for h in (100, 400, 720, 1080, 2160, 4320)] == [1, 3, 5, 8, 12, 12]
    assert grid_factor(1080, 3) == 3
    assert [grid_patch(15, s) for s in (1, 2, 4, 8)] == [15, 7, 3, 1]


def test_stream_smooths_the_thesis_statistics():
    from clearwater.stream.enhancer import StreamEnhancer

    rng = np.random.default_rng(5)
    base = rng.integers(40, 200, (48, 64, 3), dtype=np.uint8)
    frames = [np.clip(base.astype(int) + k * 6, 0, 255).astype(np.uint8) for k in range(4)]
    for f in frames:  # fixed extremes: the stretch limits stay put and the haze brightens
        f[0, 0] = 0
        f[0, 1] = 255
    plain = StreamEnhancer("rajesh2019", smoothing=False)
    np.testing.assert_array_equal(plain.process(frames[2]), clearwater.enhance(frames[2], method="rajesh2019"))
    smooth = StreamEnhancer("rajesh2019", time_constant=1.0, fps=30.0)
    for f in frames:
        smooth.process(f)
    assert set(smooth.state) == {"low", "high", "atmospheric", "white"}
    own = get_method("rajesh2019").estimate(frames[-1], **get_method("rajesh2019").defaults())
    # the smoothed atmospheric light lags behind the last frame's own
    assert np.all(smooth.state["atmospheric"] < own["atmospheric"])


def test_two_frames_in_flight_give_the_serial_results():
    # what time_method_in_flight (and a 2-worker pool) relies on: per-thread buffers,
    # nogil kernels, no shared state between concurrent frames
    from concurrent.futures import ThreadPoolExecutor

    from clearwater._timing import synthetic_frame

    frames = [synthetic_frame(160, 120, seed=k) for k in range(6)]
    serial = [clearwater.enhance(f, method="rajesh2019") for f in frames]
    with ThreadPoolExecutor(max_workers=2) as pool:
        concurrent = list(pool.map(lambda f: clearwater.enhance(f, method="rajesh2019"), frames))
    for a, b in zip(serial, concurrent, strict=True):
        np.testing.assert_array_equal(a, b)


def test_in_flight_timing_reports_throughput_and_latency():
    from clearwater._timing import synthetic_frame, time_method_in_flight

    res = time_method_in_flight("rajesh2019", synthetic_frame(64, 48), frames=5, warmup=1, workers=2)
    assert res["ms_per_frame"] > 0 and res["latency_ms"] > 0
    np.testing.assert_allclose(res["fps"], 1000.0 / res["ms_per_frame"])
    with pytest.raises(ValueError, match="workers"):
        time_method_in_flight("rajesh2019", synthetic_frame(8, 8), workers=0)


def test_grid_guided_coefficients_match_the_guided_filter_op():
    # the fast path's two-box-filter form against the float64 op: differences are
    # float32 window sums (<< 1e-4; at 1e-4 on a and b the transmission moves by less
    # than 0.04 of an 8-bit level)
    import cv2

    from clearwater.ops.grid_dehaze import grid_guided_coefficients
    from clearwater.ops.guided_filter import guided_filter_coefficients

    rng = np.random.default_rng(5)
    for shape, radius in (((270, 480), 15), ((37, 53), 4), ((5, 3), 9)):
        g = cv2.GaussianBlur(rng.random(shape).astype(np.float32), (0, 0), 2.0)
        t = cv2.GaussianBlur(rng.random(shape).astype(np.float32), (0, 0), 3.0)
        a, b = grid_guided_coefficients(g, t, radius, 1e-4)
        a64, b64 = guided_filter_coefficients(g.astype(np.float64), t.astype(np.float64), radius=radius, eps=1e-4)
        np.testing.assert_allclose(a, a64, atol=1e-4)
        np.testing.assert_allclose(b, b64, atol=1e-4)


def test_dark_grid_is_half_the_guided_filter_grid():
    from clearwater.methods.rajesh2019 import dark_grid_factor

    assert [dark_grid_factor(s) for s in (1, 2, 3, 4, 6, 8, 9, 12, 16)] == [1, 1, 1, 2, 2, 2, 3, 3, 2]


def test_fast_atmospheric_light_equals_the_shared_grid_definition(real_images):
    # A is defined on the dark-channel grid in both paths: the fast estimate (uint8 block
    # statistics) and the float64 definition agree up to P's 8-bit rounding
    from clearwater.methods.rajesh2019 import grid_atmospheric_light
    from clearwater.ops.contrast_stretch import contrast_stretch, stretch_limits

    m = get_method("rajesh2019")
    p = m.defaults()
    for name, img in real_images:
        x = img / 255.0
        lo, hi = stretch_limits(x, clip_percent=0.0)
        ref = grid_atmospheric_light(contrast_stretch(x, low=lo, high=hi), p)
        np.testing.assert_allclose(m.estimate(img, **p)["atmospheric"], ref, atol=4e-3, err_msg=name)


@pytest.mark.parametrize("threads", [1, 2])
def test_process_is_render_of_estimate(real_images, threads):
    # the one-image path (the estimate's grid work beside the first pass, bands shared by
    # two threads; the first pass's form for limits that do not clip) computes what a
    # stream's estimate + render does: bit for bit where the first pass is the same
    # (clip_percent > 0, another sigma), else up to the float32 rounding of the blur,
    # which moves a few values across the threshold's gate (measured on 24 images from
    # every dataset folder: at most 2.7e-4 of the values, 83.8 dB)
    from clearwater._threads import get_threads, set_threads

    m = get_method("rajesh2019")
    before = get_threads()[1]
    set_threads(threads)
    try:
        cases = [(name, img, {}) for name, img in real_images[::2]]
        cases += [
            ("small", real_images[0][1][:37, :53], {}),
            ("balance", real_images[2][1], {"balance": True, "white": "white-patch"}),
            ("tiny", real_images[4][1][:3, :5], {}),
        ]
        same = [("clip", real_images[1][1], {"clip_percent": 0.5}), ("chain", real_images[3][1], {"sigma": 2.0})]
        for exact, (name, img, extra) in [(False, c) for c in cases] + [(True, c) for c in same]:
            p = m.resolve(extra)
            img = np.ascontiguousarray(img)
            one, two = m.run(img, **p), m.render(img, m.estimate(img, **p), **p)
            if exact:
                np.testing.assert_array_equal(one, two, err_msg=name)
            else:
                assert (one != two).mean() <= 1e-3, name
                assert psnr(one, two) >= 70.0, name
    finally:
        set_threads(before)
    assert m.process is not None


@pytest.mark.parametrize("threads", [1, 2])
def test_dehazing_in_two_parts_equals_one_part(monkeypatch, threads):
    # each part's transmission and guided filter take the rows beyond it that the
    # erosion and the box filters read: the parts give the whole grid's values
    from clearwater._threads import get_threads, set_threads
    from clearwater._timing import synthetic_frame
    from clearwater.ops import grid_dehaze as R

    m = get_method("rajesh2019")
    p = m.defaults()
    before = get_threads()[1]
    set_threads(threads)
    try:
        for w, h in ((640, 1080), (500, 1600)):  # grid 8, 135 rows, radius 8; grid 12, 134 rows, radius 5
            img = synthetic_frame(w, h, seed=3)
            s = R.grid_factor(h)
            assert -(-h // s) >= R.SPLIT_RADII * max(1, round(p["radius"] / s))  # two parts
            stats = m.estimate(img, **p)
            two = m.render(img, stats, **p)
            monkeypatch.setattr(R, "SPLIT_RADII", 10**9)
            one = m.render(img, stats, **p)
            monkeypatch.undo()
            np.testing.assert_array_equal(two, one)
    finally:
        set_threads(before)


@pytest.mark.parametrize("where", ["estimate", "band"])
def test_process_raises_from_either_thread_without_hanging(monkeypatch, where):
    # the one-image path's two threads wait on each other's bands and parts: an error in
    # either must reach the caller, not leave the other waiting (and the helper thread
    # must be free for the next frame)
    import threading

    from clearwater._threads import get_threads, set_threads
    from clearwater._timing import synthetic_frame
    from clearwater.methods.rajesh2019 import fast, schedule

    m = get_method("rajesh2019")
    p = m.defaults()
    img = synthetic_frame(640, 1080, seed=4)
    before = get_threads()[1]
    set_threads(2)
    try:
        good = m.run(img, **p)
        if where == "estimate":

            def broken(*args, **kwargs):
                raise RuntimeError("injected")

            monkeypatch.setattr(schedule, "_estimate_grids", broken)
        else:
            kernel = fast.kernels.stretch_sharpen_pool

            def broken(*args):
                if args[-3] == 5:  # band 5, on whichever thread takes it
                    raise RuntimeError("injected")
                return kernel(*args)

            monkeypatch.setattr(fast.kernels, "stretch_sharpen_pool", broken)
        result: list = []

        def run() -> None:
            try:
                m.run(img, **p)
                result.append("returned")
            except RuntimeError as exc:
                result.append(str(exc))

        t = threading.Thread(target=run, daemon=True)
        t.start()
        t.join(timeout=30)
        assert not t.is_alive(), "process hung"
        assert result == ["injected"]
        monkeypatch.undo()
        np.testing.assert_array_equal(m.run(img, **p), good)
    finally:
        set_threads(before)
