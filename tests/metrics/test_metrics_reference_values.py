"""Every row of shared/reference/metric_values.csv and u45_published_subset.csv, at the README's tolerances.

Tolerances (shared/reference/README.md): 1e-6 relative for UIQM ``funiegan`` and
``matlab`` (the reference accumulates in float32), 1e-7 absolute for ``matlab-u45``,
1e-4 for UCIQE ``matlab`` and 1e-6 for ``jou-uip``; the published U45 UCIQE (MATLAB's
own numbers) agrees with ``matlab`` to 5e-5.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from clearwater.io import read_image
from clearwater.metrics import uciqe, uiqm

ROOT = Path(__file__).resolve().parents[2]
_SHARED = Path(__import__("os").environ.get("CLEARWATER_SHARED", ROOT.parent / "shared"))
METRIC_VALUES = _SHARED / "reference" / "metric_values.csv"
U45_SUBSET = _SHARED / "reference" / "u45_published_subset.csv"

#: Tolerances from shared/reference/README.md, as (rtol, atol).
TOLERANCE = {
    ("uiqm", "funiegan"): (1e-6, 0.0),
    ("uiqm", "matlab"): (1e-6, 0.0),
    ("uiqm", "matlab-u45"): (0.0, 1e-7),
    ("uciqe", "matlab"): (0.0, 1e-4),
    ("uciqe", "jou-uip"): (0.0, 1e-6),
}
COMPONENTS = {"uiqm": ("uicm", "uism", "uiconm"), "uciqe": ("sigma_c", "con_l", "mu_s")}
#: U45 method labels of the published table -> folders of shared/datasets/u45.
U45_FOLDERS = {
    "Raws": "raw",
    "FE": "method_outputs/FE_fusion",
    "RB": "method_outputs/RB_retinex",
    "UDCP": "method_outputs/UDCP",
}
U45_UCIQE_ATOL = 5e-5
U45_UIQM_ATOL = 1e-7


def _rows(path: Path) -> list[dict]:
    if not path.is_file():
        return []
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _id(row: dict) -> str:
    return f"{Path(row['image']).parent.name}/{Path(row['image']).name}-{row['metric']}-{row['variant']}"


METRIC_ROWS = _rows(METRIC_VALUES)
U45_ROWS = _rows(U45_SUBSET)


def _score(metric: str, image: np.ndarray, variant: str):
    return uiqm(image, variant) if metric == "uiqm" else uciqe(image, variant)


def _expect(got: float, want: str, rtol: float, atol: float, what: str) -> None:
    ref = float(want)
    if math.isnan(ref):
        assert math.isnan(got), f"{what}: expected NaN, got {got}"
    else:
        np.testing.assert_allclose(got, ref, rtol=rtol, atol=atol, err_msg=what)


@pytest.mark.parametrize("row", METRIC_ROWS, ids=[_id(r) for r in METRIC_ROWS])
def test_metric_matches_reference_row(row, reference_dir):
    image = read_image(reference_dir.parent / row["image"])
    result = _score(row["metric"], image, row["variant"])
    assert result.variant == row["variant"]
    rtol, atol = TOLERANCE[(row["metric"], row["variant"])]
    if row["value"] == "error":
        # the reference crashed (e.g. ZeroDivisionError on a 7x5 image): we return NaN with a reason
        assert math.isnan(result.value)
        assert result.reason
        return
    _expect(result.value, row["value"], rtol, atol, f"{_id(row)} value")
    if math.isnan(result.value):
        assert result.reason, "a NaN value must carry its reason"
    else:
        assert result.reason is None
    for name in COMPONENTS[row["metric"]]:
        if row[name] != "":
            _expect(getattr(result, name), row[name], rtol, atol, f"{_id(row)} {name}")


def test_reference_csv_covers_every_variant(reference_dir):
    seen = {(r["metric"], r["variant"]) for r in METRIC_ROWS}
    assert seen == set(TOLERANCE)


@pytest.mark.parametrize("row", U45_ROWS, ids=[f"{r['method']}-{r['image']}" for r in U45_ROWS])
def test_u45_published_row(row, datasets):
    folder = datasets / "u45" / U45_FOLDERS[row["method"]]
    matches = sorted(folder.glob(f"{row['image']}.*"))
    assert len(matches) == 1, f"expected one file named {row['image']}.* in {folder}, found {matches}"
    image = read_image(matches[0])
    q = uiqm(image, "matlab-u45")
    # the published table prints 9-10 significant digits for the raw images: compare what was printed
    for name in ("uiqm", "uicm", "uism", "uiconm"):
        got = q.value if name == "uiqm" else getattr(q, name)
        np.testing.assert_allclose(got, float(row[name]), rtol=0, atol=U45_UIQM_ATOL, err_msg=f"{name} of {matches[0]}")
    np.testing.assert_allclose(uciqe(image, "matlab").value, float(row["uciqe"]), rtol=0, atol=U45_UCIQE_ATOL)


#: Means over the 45 U45 images as published (Li et al., arXiv:1906.06819; shared/datasets/README.md),
#: printed to 4 decimals: (UIQM as matlab-u45, UCIQE as matlab).
U45_PUBLISHED_MEANS = {
    "raw": (2.3472, 0.4814),
    "method_outputs/FE_fusion": (4.1096, 0.6449),
    "method_outputs/RB_retinex": (4.9391, 0.6061),
    "method_outputs/UDCP": (3.8758, 0.5872),
}
#: Half a unit in the 4th decimal the table prints, plus the 5e-5 per-image UCIQE agreement.
U45_MEAN_ATOL = 5e-5
U45_MEAN_UCIQE_ATOL = 1e-4


@pytest.mark.parametrize("folder", list(U45_PUBLISHED_MEANS), ids=lambda f: f.rsplit("/", 1)[-1])
def test_u45_published_means_over_45_images(folder, datasets):
    files = sorted((datasets / "u45" / folder).glob("*.png"))
    assert len(files) == 45
    q = [uiqm(read_image(f), "matlab-u45").value for f in files]
    u = [uciqe(read_image(f), "matlab").value for f in files]
    want_q, want_u = U45_PUBLISHED_MEANS[folder]
    np.testing.assert_allclose(np.mean(q), want_q, rtol=0, atol=U45_MEAN_ATOL)
    np.testing.assert_allclose(np.mean(u), want_u, rtol=0, atol=U45_MEAN_UCIQE_ATOL)
