"""``clearwater synth [CLEAN...] -o OUTDIR``: render underwater / mine-water pairs with ground truth.

Writes ``OUTDIR/raw/NAME`` (the degraded image) and ``OUTDIR/reference/NAME`` (the
clean image) with the same file names, plus ``OUTDIR/synth.json`` recording the
settings and the water coefficients used. With no CLEAN input it renders the built-in
procedural scenes. The model is :mod:`clearwater.synth.render`.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import TypedDict

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from ..io.image import read_image_with_meta, write_image
from ..synth.geometry import DISTANCE_KINDS, distance_map
from ..synth.render import LIGHTS, render_underwater
from ..synth.scenes import builtin_scenes, scene_distance_map
from ..synth.water import WATER_TYPES
from ._common import check_output_folder, parse_size
from .enhance import _image_files, _is_within


class _RenderSettings(TypedDict):
    """The rendering options of one ``clearwater synth`` run, as ``render_underwater`` takes them."""

    water: str
    light: str
    turbidity: float
    particles: float
    noise: float
    seed: int


console = Console(stderr=True, soft_wrap=True)

_WATER_HELP = "Water type: " + ", ".join(WATER_TYPES) + "."
_LIGHT_HELP = "Lights: " + "|".join(LIGHTS) + "."


def _fail(message: str, code: int = 2) -> typer.Exit:
    console.print(f"[bold red]error:[/] {escape(message)}", highlight=False)  # paths may hold "[...]"
    return typer.Exit(code)


def _clean_inputs(inputs: list[Path], outdir: Path) -> list[Path]:
    files: list[Path] = []
    for inp in inputs:
        if not inp.exists():
            raise ValueError(f"input {inp}: no such file or folder")
        if inp.is_dir():
            if _is_within(outdir.resolve(), inp.resolve()):
                raise ValueError(f"output folder {outdir} is inside input folder {inp}; choose an -o outside it")
            found = _image_files(inp)
            if not found:
                raise ValueError(f"input folder {inp} holds no images")
            files.extend(found)
        else:
            files.append(inp)
    names = [f.name for f in files]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"several inputs are named {', '.join(dup)}: raw/ and reference/ keep file names flat")
    return files


def _clear_previous_run(output: Path, raw_dir: Path, ref_dir: Path, *, overwrite: bool) -> None:
    """Refuse to mix two runs in one folder; with ``overwrite``, remove the earlier run's pairs.

    Only files that the earlier run's ``synth.json`` lists are removed: anything else in
    ``raw/`` or ``reference/`` stops the command, so no file of the user's is deleted.
    """
    previous = [p for d in (raw_dir, ref_dir) if d.is_dir() for p in sorted(d.rglob("*")) if p.is_file()]
    if not previous:
        return
    if not overwrite:
        raise _fail(
            f"-o {output} already holds {len(previous)} file(s) in raw/ and reference/ from an earlier run; "
            "pass --overwrite to replace them, or choose another -o"
        )
    try:
        listed = set(json.loads((output / "synth.json").read_text())["images"])
    except (OSError, ValueError, KeyError, TypeError):
        listed = set()
    for p in previous:
        rel = p.relative_to(raw_dir if raw_dir in p.parents else ref_dir).as_posix()
        if rel not in listed:
            raise _fail(
                f"--overwrite: {p} was not written by clearwater synth (not listed in "
                f"{output / 'synth.json'}); move it away or choose another -o"
            )
    for p in previous:
        p.unlink()


def register(app: typer.Typer) -> None:
    """Add ``synth`` to the app."""

    @app.command("synth")
    def synth_cmd(
        clean: list[Path] | None = typer.Argument(
            None, metavar="CLEAN", help="Clean images or folders; none: the built-in scenes."
        ),
        output: Path = typer.Option(
            ..., "-o", "--output", help="Output folder: raw/ and reference/ are written in it."
        ),
        water: str = typer.Option("coastal-3C", "--water", help=_WATER_HELP),
        light: str = typer.Option("lamp", "--light", help=_LIGHT_HELP),
        turbidity: float = typer.Option(1.0, "--turbidity", help="Scales attenuation and scattering (0 < X <= 20)."),
        particles: float = typer.Option(0.0, "--particles", help="Suspended particle density (0..10)."),
        noise: float = typer.Option(1.0, "--noise", help="Sensor noise scale (0 = none, 1 = default sensor)."),
        seed: int = typer.Option(0, "--seed", help="Seed for scenes, particles and noise."),
        size: str = typer.Option("640x480", "--size", help="Size WxH of the built-in scenes."),
        geometry: str = typer.Option("wall", "--geometry", help="Distance map for CLEAN inputs: wall|tunnel."),
        distance: float = typer.Option(1.5, "--distance", help="Wall distance on the optical axis (m), CLEAN inputs."),
        tilt: float = typer.Option(20.0, "--tilt", help="Wall tilt about the vertical axis (degrees), CLEAN inputs."),
        overwrite: bool = typer.Option(False, "--overwrite", help="Replace the pairs of an earlier run in OUTDIR."),
    ) -> None:
        """Render synthetic underwater / mine-water images with their ground truth."""
        check_output_folder(output)
        if water not in WATER_TYPES:
            from ..methods.registry import close_matches

            raise _fail(f"--water: unknown water type {water!r}; " + close_matches(water, list(WATER_TYPES)))
        if light not in LIGHTS:
            raise _fail(f"--light must be one of {'|'.join(LIGHTS)}, got {light!r}")
        if geometry not in DISTANCE_KINDS:
            raise _fail(f"--geometry must be one of {'|'.join(DISTANCE_KINDS)}, got {geometry!r}")
        render_kw: _RenderSettings = {
            "water": water,
            "light": light,
            "turbidity": turbidity,
            "particles": particles,
            "noise": noise,
            "seed": seed,
        }
        try:  # validate every setting before any work
            render_underwater(builtin_scenes((16, 16))["colour-chart"], distance_map("wall", (16, 16)), **render_kw)
            distance_map(geometry, (16, 16), distance=distance, tilt_deg=tilt)
            wh = parse_size(size)
            files = _clean_inputs(list(clean or []), output)
            scenes = {} if files else builtin_scenes(wh, seed=seed)
        except (ValueError, typer.BadParameter) as exc:
            message = str(exc)
            library_names = {
                "turbidity": "--turbidity",
                "particles": "--particles",
                "noise": "--noise",
                "distance": "--distance",
                "tilt_deg": "--tilt",
            }
            for name, option in library_names.items():
                if message.startswith(f"{name} "):
                    message = option + message[len(name) :]  # the option the user typed
            raise _fail(message) from None

        raw_dir, ref_dir = output / "raw", output / "reference"
        items: list[tuple[str, Path | str]] = []
        if files:
            items = [(f.name, f) for f in files]
        else:
            items = [(f"{name}.png", name) for name in scenes]

        _clear_previous_run(output, raw_dir, ref_dir, overwrite=overwrite)

        failures: list[str] = []
        start = time.perf_counter()
        columns = (
            TextColumn(f"[bold blue]synth[/] {water}, {light}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
        )
        with Progress(*columns, console=console) as progress:
            task = progress.add_task("synth", total=len(items))
            for name, item in items:
                try:
                    if isinstance(item, Path):
                        rgb, meta = read_image_with_meta(item)
                        h, w = rgb.shape[:2]
                        depth = distance_map(geometry, (w, h), distance=distance, tilt_deg=tilt)
                        bit_depth = meta.bit_depth
                        clean_img = rgb
                    else:
                        clean_img = scenes[item]
                        depth = scene_distance_map(item, wh)
                        bit_depth = 8
                    raw = render_underwater(clean_img, depth, **render_kw)
                    write_image(raw_dir / name, raw, bit_depth=bit_depth)
                    write_image(ref_dir / name, clean_img, bit_depth=bit_depth)
                except Exception as exc:  # noqa: BLE001 - carry on past a bad file, name it
                    failures.append(str(exc) if str(item) in str(exc) else f"{item}: {exc}")
                progress.advance(task)

        w_type = WATER_TYPES[water]
        record = {
            "settings": {
                **render_kw,
                "size": size if not files else None,
                "geometry": geometry if files else "scene",
                "distance_m": distance if files else None,
                "tilt_deg": tilt if files else None,
            },
            "water": {
                "name": w_type.name,
                "description": w_type.description,
                "source": w_type.source,
                "attenuation_per_m_rgb": list(w_type.attenuation),
                "scattering_per_m_rgb": list(w_type.scattering),
            },
            "images": [name for name, _ in items],
        }
        output.mkdir(parents=True, exist_ok=True)
        (output / "synth.json").write_text(json.dumps(record, indent=2) + "\n")
        done = len(items) - len(failures)
        console.print(
            f"[bold]{done}[/] pairs rendered in {time.perf_counter() - start:.1f} s -> {escape(str(raw_dir))} and "
            f"{escape(str(ref_dir))}",
            highlight=False,
        )
        for line in failures:
            console.print(f"[red]failed:[/] {escape(line)}", highlight=False)
        if failures:
            raise typer.Exit(1)
