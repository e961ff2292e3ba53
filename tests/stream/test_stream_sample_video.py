"""On the shared sample video: smoothing at least halves the default method's flicker.

(rajesh2019 is checked on the same video by benchmarks/bench_video.py: at about 0.1 s a
720p frame it is too slow for the test suite.)
"""

from __future__ import annotations

import numpy as np
import pytest

from clearwater.api import DEFAULT_METHOD
from clearwater.io.image import read_image
from clearwater.io.video import VideoFrame, VideoReader
from clearwater.methods import get_method
from clearwater.methods.registry import Method
from clearwater.stream import StreamEnhancer
from clearwater.stream.flicker import FlickerMeter
from clearwater.stream.transcode import DEFAULT_FLICKER_STEP


@pytest.mark.slow
def test_smoothing_halves_the_default_methods_flicker_on_the_sample(datasets):
    video = datasets / "video" / "degraded_video.mp4"
    if not video.is_file():
        pytest.skip(f"{video} is missing")
    try:
        get_method(DEFAULT_METHOD)
    except ImportError as exc:  # the default method's module has not landed yet
        pytest.skip(f"default method {DEFAULT_METHOD!r} not importable: {exc}")
    smooth, raw = StreamEnhancer(DEFAULT_METHOD), StreamEnhancer(DEFAULT_METHOD, smoothing=False)
    on, off = FlickerMeter(step=DEFAULT_FLICKER_STEP), FlickerMeter(step=DEFAULT_FLICKER_STEP)
    with VideoReader(video, audio=False) as reader:
        smooth.fps = raw.fps = float(reader.info.fps)
        for item in reader:
            assert isinstance(item, VideoFrame)
            on.update(item.rgb, smooth.process(item.rgb, item.time))
            off.update(item.rgb, raw.process(item.rgb, item.time))
    assert on.frames == 273
    assert smooth.scene_cuts == 0  # one continuous shot
    assert off.value > 0.1  # the unsmoothed method does flicker
    assert on.value <= 0.5 * off.value


#: Mean colour as the statistic, the frame returned as it is (test only): cuts are what is checked.
MEAN = Method(
    "test-mean",
    "-",
    "-",
    (),
    lambda image, stats: image.copy(),
    estimate=lambda image: {"mean": image.reshape(-1, 3).mean(axis=0)},
)


@pytest.mark.parametrize(
    "first, second",
    [
        ("uieb_challenging60/raw", "ruie_uccs/blue"),
        ("oceandark_lowlight/raw", "ruie_uccs/green"),
        ("ruie_uccs/green", "ruie_uccs/blue"),
    ],
)
def test_a_cut_between_real_scenes_restarts_the_average(datasets, first, second):
    a = read_image(sorted((datasets / first).iterdir())[0])
    b = read_image(sorted((datasets / second).iterdir())[0])
    b = np.ascontiguousarray(b)
    s = StreamEnhancer(MEAN)
    for _ in range(3):
        s.process(a)
    s.process(b)
    assert s.scene_cuts == 1
    np.testing.assert_allclose(s.state["mean"], b.reshape(-1, 3).mean(axis=0))
