"""``clearwater demo [-o DIR]``: synthetic mine and sea water, enhanced, on one page."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console
from rich.markup import escape

from ..synth.demo import DEMO_METHODS, build_demo
from ._common import check_output_folder, fail, parse_size

_DEMO_METHODS_TEXT = ", ".join(DEMO_METHODS)

console = Console(stderr=True, soft_wrap=True)


def register(app: typer.Typer) -> None:
    """Add ``demo`` to the app."""

    @app.command("demo")
    def demo_cmd(
        output: Path = typer.Option(Path("demo-output"), "-o", "--output", help="Folder for index.html and images/."),
        size: str = typer.Option("640x480", "--size", help="Scene size WxH."),
        methods: list[str] | None = typer.Option(
            None, "--method", "-m", help=f"Method to show (repeatable; default: {_DEMO_METHODS_TEXT})."
        ),
        seed: int = typer.Option(0, "--seed", help="Seed for scenes, particles and noise."),
    ) -> None:
        """Render built-in scenes through brown, green and blue water, enhance them, and write a page."""
        wh = parse_size(size)
        if wh[0] < 16 or wh[1] < 16:
            raise typer.BadParameter(f"scenes need at least 16x16 pixels, got {size!r}", param_hint="--size")
        check_output_folder(output)
        chosen = tuple(methods) if methods else DEMO_METHODS
        if methods:  # a name typed on the command line is checked before anything renders
            from ..methods import get_method

            for m in methods:
                try:
                    get_method(m)
                except (ValueError, KeyError) as exc:
                    raise fail(f"--method: {exc}") from None
        with console.status("rendering the demo...") as status:
            result = build_demo(
                output, size=wh, methods=chosen, seed=seed, progress=lambda msg: status.update(f"rendering {msg}...")
            )
        for m, why in result.missing_methods.items():
            console.print(f"[yellow]note:[/] {escape(f'method {m} left out: {why}')}", highlight=False)
        console.print(f"demo written in {result.seconds:.1f} s", highlight=False)
        typer.echo(f"open {result.index.resolve().as_uri()}")
        if result.missing_methods:  # the page is written, but incomplete: say so in the exit status
            raise typer.Exit(1)
