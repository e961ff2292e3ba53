"""``clearwater warmup [--method M ...]``: compile methods' kernels ahead of their first frame."""

from __future__ import annotations

import typer
from rich.console import Console
from rich.markup import escape

from ._common import fail

console = Console(stderr=True, soft_wrap=True)


def register(app: typer.Typer) -> None:
    """Add ``warmup`` to the app."""

    @app.command("warmup")
    def warmup_cmd(
        methods: list[str] | None = typer.Option(
            None,
            "--method",
            "-m",
            help="Method to compile (repeatable; 'all' for every method; default: the default method).",
        ),
    ) -> None:
        """Compile the kernels of the methods named (for a robot's image build or a ROS launch), so that
        the first frame after it is enhanced at full speed. Kernels already in the cache are only loaded."""
        from .._jit import cache_dir, warmup
        from ..api import DEFAULT_METHOD
        from ..methods import method_names

        chosen = list(methods) if methods else [DEFAULT_METHOD]
        if "all" in chosen:
            chosen = method_names()
        try:
            results = warmup(
                chosen, progress=lambda name: console.print(f"warming up {escape(name)}...", highlight=False)
            )
        except ValueError as exc:  # an unknown name: the message lists close matches
            raise fail(f"--method: {exc}") from None
        for r in results:
            what = (
                f"compiled {r.compiled} kernel signatures"
                if r.compiled
                else "nothing to compile (its kernels, if any, came from the cache)"
            )
            typer.echo(f"{r.method}: {what} in {r.seconds:.1f} s")
        typer.echo(f"kernel cache: {cache_dir()}")
