"""The measured peak-memory factors behind ``clearwater enhance --max-memory``."""

from __future__ import annotations

from clearwater.methods.peak_memory import PEAK_BYTES_PER_PIXEL, peak_bytes


def test_every_factor_is_positive_and_the_reference_path_needs_at_least_the_input():
    for name, (fast, ref) in PEAK_BYTES_PER_PIXEL.items():
        assert fast >= 3, name  # the uint8 RGB input alone is 3 bytes a pixel
        assert ref >= 12, name  # the float32 RGB input alone is 12


def test_fusion2018_at_100_megapixels_matches_what_it_was_seen_to_take():
    # 12.3 GB was observed for a 100-megapixel PNG; the estimate is within 10 % of it
    assert abs(peak_bytes("fusion2018", 100_000_000) - 12.3e9) < 1.23e9


def test_a_method_not_measured_gets_the_largest_factor():
    biggest = max(v[0] for v in PEAK_BYTES_PER_PIXEL.values())
    assert peak_bytes("not-measured-yet", 1000) == 1000 * biggest
