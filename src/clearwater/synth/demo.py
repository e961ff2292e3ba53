"""The demo: built-in scenes through brown, green and blue water, enhanced, scored, shown on a page.

:func:`build_demo` renders every built-in scene (:mod:`clearwater.synth.scenes`)
through the demo's water types with the robot's lamp, runs the demo's methods on the
raw images, scores raw and enhanced images by PSNR against the ground truth, and
writes the images and an ``index.html`` that shows them side by side.
"""

from __future__ import annotations

import html
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .._image import to_uint8
from ..io.image import write_image
from ..metrics.full_reference import psnr
from .render import BACKSCATTER_PHASE, LIGHTS, render_underwater
from .scenes import builtin_scenes, scene_distance_map
from .water import WATER_TYPES

__all__ = ["DEMO_METHODS", "DEMO_WATERS", "DemoResult", "build_demo", "psnr"]

#: The methods the demo runs: the thesis pipeline and its CLAHE variant, and
#: clearwater's default method beside them, so a newcomer sees what `enhance` does.
DEMO_METHODS: tuple[str, ...] = ("rajesh2019", "rajesh2019-clahe", "clearwater")
#: The demo's waters: label -> water type of :data:`~clearwater.synth.water.WATER_TYPES`.
DEMO_WATERS: dict[str, str] = {"brown": "mine-brown", "green": "coastal-5C", "blue": "ocean-II"}
#: Scene captions on the page.
SCENE_CAPTIONS = {
    "mine-wall": "Mine wall with a timber set, mineral samples and a colour chart (wall tilted 25 degrees, 1.5 m)",
    "colour-chart": "Colour chart, 24 patches of known sRGB value (frontal, 1.2 m)",
    "tunnel": "Timbered tunnel with a muddy floor, seen along its axis (radius 1 m, 4.5 m deep)",
}


@dataclass
class DemoResult:
    """What :func:`build_demo` wrote."""

    index: Path
    scores: dict[tuple[str, str, str], float] = field(default_factory=dict)  # (scene, water, method|raw) -> dB
    missing_methods: dict[str, str] = field(default_factory=dict)  # method -> why it did not run
    seconds: float = 0.0


def build_demo(
    outdir: str | Path,
    *,
    size: tuple[int, int] = (640, 480),
    methods: tuple[str, ...] = DEMO_METHODS,
    waters: dict[str, str] | None = None,
    light: str = "lamp",
    particles: float = 0.4,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> DemoResult:
    """Render, enhance and score the demo; write ``outdir/index.html`` and ``outdir/images/``.

    A method that is not available (not registered yet, or failing to import) is left
    out and named on the page and in :attr:`DemoResult.missing_methods`.
    """
    from ..api import enhance
    from ..methods import get_method

    start = time.perf_counter()
    outdir = Path(outdir)
    img_dir = outdir / "images"
    waters = dict(DEMO_WATERS if waters is None else waters)
    for label, name in waters.items():
        if name not in WATER_TYPES:
            raise ValueError(f"demo water {label!r}: unknown water type {name!r}; valid: {', '.join(WATER_TYPES)}")
    usable: list[str] = []
    result = DemoResult(index=outdir / "index.html")
    for m in methods:
        try:
            get_method(m)
            usable.append(m)
        except (ValueError, ImportError, AttributeError) as exc:
            result.missing_methods[m] = f"{type(exc).__name__}: {exc}"

    scenes = builtin_scenes(size, seed=seed)
    rows: list[dict] = []
    for scene, clean in scenes.items():
        depth = scene_distance_map(scene, size)
        truth = to_uint8(clean)
        write_image(img_dir / f"{scene}_truth.png", truth)
        for label, water in waters.items():
            if progress:
                progress(f"{scene} in {label} water")
            raw = to_uint8(render_underwater(clean, depth, water=water, light=light, particles=particles, seed=seed))
            stem = f"{scene}_{label}"
            write_image(img_dir / f"{stem}_raw.png", raw)
            cells = [("raw", f"images/{stem}_raw.png", psnr(raw, truth))]
            result.scores[(scene, label, "raw")] = cells[0][2]
            for m in usable:
                try:
                    out = enhance(raw, method=m)
                except Exception as exc:  # noqa: BLE001 - a method in progress must not stop the demo
                    result.missing_methods[m] = f"{type(exc).__name__}: {exc}"
                    continue
                write_image(img_dir / f"{stem}_{m}.png", out)
                score = psnr(out, truth)
                result.scores[(scene, label, m)] = score
                cells.append((m, f"images/{stem}_{m}.png", score))
            rows.append(
                {"scene": scene, "label": label, "water": water, "truth": f"images/{scene}_truth.png", "cells": cells}
            )
    result.index.write_text(
        _page(rows, waters, usable, result.missing_methods, size, light, particles, seed), encoding="utf-8"
    )
    result.seconds = time.perf_counter() - start
    return result


_CSS = """
:root { --ink:#1d2733; --muted:#5b6b7c; --line:#dde3ea; --bg:#f6f8fa; --card:#fff; --accent:#0b6e99; }
* { box-sizing: border-box; }
body {
  margin:0;
  font:15px/1.55 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;
  color:var(--ink);
  background:var(--bg);
}
header { background:linear-gradient(120deg,#0b3d5c,#0b6e99 60%,#3a8f7a); color:#fff; padding:28px 40px 24px; }
header h1 { margin:0 0 4px; font-size:26px; font-weight:650; letter-spacing:.2px; }
header p { margin:0; opacity:.9; max-width:980px; }
main { padding:24px 40px 48px; max-width:1500px; margin:0 auto; }
section.card {
  background:var(--card);
  border:1px solid var(--line);
  border-radius:10px;
  padding:18px 22px;
  margin:0 0 22px;
}
h2 { font-size:19px; margin:0 0 10px; }
h3 { font-size:16px; margin:18px 0 8px; color:var(--accent); }
.model { display:grid; grid-template-columns: minmax(0,1.25fr) minmax(0,1fr); gap:24px; }
.eq {
  font-family:"STIX Two Math","Cambria Math",Georgia,serif;
  font-size:17px;
  background:var(--bg);
  border-radius:8px;
  padding:10px 14px;
  margin:8px 0;
}
table.coef { border-collapse:collapse; font-size:13.5px; width:100%; }
table.coef th, table.coef td { border-bottom:1px solid var(--line); padding:5px 8px; text-align:right; }
table.coef th:first-child, table.coef td:first-child { text-align:left; }
.row { display:grid; gap:10px; margin:6px 0 16px; }
figure { margin:0; background:var(--bg); border:1px solid var(--line); border-radius:8px; overflow:hidden; }
figure img { display:block; width:100%; height:auto; cursor:zoom-in; }
figcaption { padding:6px 9px; font-size:13px; display:flex; justify-content:space-between; gap:8px; }
figcaption b { font-weight:600; }
.psnr { font-variant-numeric: tabular-nums; color:var(--muted); }
.best .psnr { color:#137a3a; font-weight:650; }
.tag {
  display:inline-block;
  font-size:12px;
  padding:1px 8px;
  border-radius:999px;
  color:#fff;
  margin-left:6px;
  vertical-align:2px;
}
.tag.brown { background:#7a5a2b; } .tag.green { background:#3f7d4a; } .tag.blue { background:#1f5f99; }
.note { color:var(--muted); font-size:13.5px; }
.warn { background:#fff6e0; border:1px solid #f0d48a; border-radius:8px; padding:8px 12px; font-size:14px; }
footer { color:var(--muted); font-size:13px; padding:0 40px 30px; max-width:1500px; margin:0 auto; }
#zoom {
  position:fixed;
  inset:0;
  background:rgba(10,20,30,.88);
  display:none;
  align-items:center;
  justify-content:center;
  cursor:zoom-out;
}
#zoom img { max-width:94vw; max-height:92vh; border-radius:6px; box-shadow:0 8px 40px rgba(0,0,0,.5); }
#zoom.on { display:flex; }
"""

_JS = """
window.addEventListener('load', () => {
  const imgs = [...document.querySelectorAll('figure img')];
  const broken = imgs.filter(im => !(im.complete && im.naturalWidth > 0)).length;
  document.body.dataset.imagesLoaded = imgs.length - broken;
  document.body.dataset.imagesBroken = broken;
});
const z = document.getElementById('zoom'), zi = z.querySelector('img');
document.querySelectorAll('figure img').forEach(im => im.addEventListener('click', () => {
  zi.src = im.src;
  z.classList.add('on');
}));
z.addEventListener('click', () => z.classList.remove('on'));
document.addEventListener('keydown', e => { if (e.key === 'Escape') z.classList.remove('on'); });
"""


def _fmt_db(v: float) -> str:
    return "identical" if math.isinf(v) else f"{v:.2f} dB"


def _page(rows, waters, methods, missing, size, light, particles, seed) -> str:
    e = html.escape
    coef_rows = "".join(
        f"<tr><td>{e(label)} <span class='note'>({e(name)})</span></td>"
        + "".join(f"<td>{v:.3f}</td>" for v in WATER_TYPES[name].attenuation)
        + "".join(f"<td>{v:.3f}</td>" for v in WATER_TYPES[name].scattering)
        + "</tr>"
        for label, name in waters.items()
    )
    lamps = LIGHTS[light]
    lamp_text = (
        f"{len(lamps)} lamp{'s' if len(lamps) != 1 else ''} beside the camera, beam half-power half-angle "
        f"{lamps[0].half_angle_deg:.0f}&deg;"
        if lamps
        else "no lamp (daylight from above)"
    )
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        "<meta name='viewport' content='width=device-width, initial-scale=1'>",
        "<title>clearwater demo: synthetic mine and sea water</title>",
        f"<style>{_CSS}</style></head><body>",
        "<header><h1>clearwater demo: seeing through mine and sea water</h1>",
        "<p>Synthetic scenes with known ground truth, rendered through brown mine water, green coastal water "
        "and blue ocean water, lit by the robot's own lamp, then enhanced. Each picture is scored by PSNR "
        "against the ground truth (higher is closer). Click a picture to enlarge it.</p></header><main>",
        "<section class='card'><h2>How the raw images are made</h2><div class='model'><div>",
        "<p>A simple physically based image formation model (McGlamery 1975; Jaffe 1990; in the form of "
        "Akkaynak &amp; Treibitz, CVPR 2018), per colour channel <i>c</i>, in linear light:</p>",
        "<div class='eq'>I<sub>c</sub> = J<sub>c</sub> &middot; E<sub>c</sub>(P)/&pi; &middot; "
        "e<sup>&minus;c<sub>c</sub> d</sup> + B<sub>c</sub></div>",
        "<div class='eq'>E<sub>c</sub>(P) = I(&theta;) cos i / |P&minus;L|<sup>2</sup> &middot; "
        "e<sup>&minus;c<sub>c</sub> |P&minus;L|</sup>, &nbsp; B<sub>c</sub> = &int;<sub>0</sub><sup>d</sup> "
        "&beta;<sub>c</sub> E<sub>c</sub>(s) e<sup>&minus;c<sub>c</sub> s</sup> ds</div>",
        "<p><b>J</b> is the clean scene (the ground truth), <b>d</b> the distance along the pixel's ray, "
        "<b>c<sub>c</sub></b> the attenuation coefficient. The lamp's light is attenuated on its way to the "
        "scene <i>and</i> back to the camera, falls off with the inverse square of the distance and with the "
        "angle from the beam axis; the water between camera and scene scatters lamp light back (backscatter "
        f"<b>B</b>, &beta; = b &middot; {BACKSCATTER_PHASE} sr<sup>&minus;1</sup>). The camera adds natural "
        "vignetting (cos<sup>4</sup>), automatic exposure, and shot and read noise; suspended particles "
        "show as bright specks.</p>",
        f"<p class='note'>Settings: {size[0]}&times;{size[1]} px, {lamp_text}, particles {particles}, "
        f"seed {seed}. Ocean and coastal coefficients: Jerlov (1976) <i>Marine Optics</i>, Table XXVII, "
        "averaged over camera bands; mine water: clear water plus dissolved/colloidal absorption "
        "(Bricaud et al. 1981 spectral shape) and particles, coefficients chosen.</p></div><div>",
        "<table class='coef'><thead><tr><th></th><th colspan='3'>attenuation c (m<sup>&minus;1</sup>)</th>"
        "<th colspan='3'>scattering b (m<sup>&minus;1</sup>)</th></tr><tr><th>water</th><th>R</th><th>G</th>"
        "<th>B</th><th>R</th><th>G</th><th>B</th></tr></thead>",
        f"<tbody>{coef_rows}</tbody></table><p class='note'>The raw picture is the camera's view through "
        "the water; the last picture of each row is the clean scene the PSNR is measured against.</p>"
        "</div></div></section>",
    ]
    if missing:
        items = "".join(f"<li><code>{e(m)}</code>: {e(why)}</li>" for m, why in missing.items())
        parts.append(
            "<section class='card warn'>Methods left out or incomplete (not registered in this build, "
            f"or failed while rendering; each reason below):<ul>{items}</ul></section>"
        )
    scenes: dict[str, list[dict]] = {}
    for row in rows:
        scenes.setdefault(row["scene"], []).append(row)
    ncols = 2 + len(methods)
    for scene, srows in scenes.items():
        parts.append(f"<section class='card'><h2>{e(SCENE_CAPTIONS.get(scene, scene))}</h2>")
        for row in srows:
            best = max((c[2] for c in row["cells"]), default=None)
            parts.append(
                f"<h3>{e(row['label'].capitalize())} water <span class='tag {e(row['label'])}'>"
                f"{e(row['water'])}</span></h3>"
            )
            parts.append(f"<div class='row' style='grid-template-columns:repeat({ncols},minmax(0,1fr))'>")
            for name, src, score in row["cells"]:
                title = "raw" if name == "raw" else name
                cls = " class='best'" if score == best and len(row["cells"]) > 1 else ""
                parts.append(
                    f"<figure{cls}><img src='{e(src)}' alt='{e(scene)} {e(row['label'])} {e(name)}' "
                    f"><figcaption><b>{e(title)}</b><span class='psnr'>PSNR "
                    f"{_fmt_db(score)}</span></figcaption></figure>"
                )
            parts.append(
                f"<figure><img src='{e(row['truth'])}' alt='{e(scene)} ground truth'>"
                "<figcaption><b>ground truth</b><span class='psnr'>the clean scene</span></figcaption>"
                "</figure></div>"
            )
        parts.append("</section>")
    parts.append(
        "</main><footer>Made by <code>clearwater demo</code>. References: J. S. Jaffe, "
        "&ldquo;Computer modeling and the design of optimal underwater imaging systems&rdquo;, IEEE J. "
        "Oceanic Eng. 15(2), 1990; D. Akkaynak and T. Treibitz, &ldquo;A revised underwater image "
        "formation model&rdquo;, CVPR 2018; N. G. Jerlov, <i>Marine Optics</i>, Elsevier, 1976; "
        "A. Bricaud, A. Morel and L. Prieur, Limnol. Oceanogr. 26, 1981.</footer>"
    )
    parts.append(f"<div id='zoom'><img alt='enlarged'></div><script>{_JS}</script></body></html>\n")
    return "".join(parts)
