"""The ``clearwater`` command line: parse, call the library, render. No image maths here.

Each command lives in its own module with a ``register(app)`` function; the list
below is the whole command set, written out.
"""

from __future__ import annotations

import typer

from . import bag, bench, demo, enhance, methods, metrics, speed, synth, train, video, warmup

app = typer.Typer(
    name="clearwater",
    help="Underwater robot image enhancement: enhance, measure, compare, stream.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        from .. import __version__

        typer.echo(f"clearwater {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """Underwater robot image enhancement: enhance, measure, compare, stream."""


for _module in (enhance, methods, speed, demo, metrics, bench, synth, video, bag, train, warmup):
    _module.register(app)


def main() -> None:
    """Console-script entry point."""
    from .._jit import announce_compiles

    announce_compiles()  # a line on stderr when kernels compile (a first run, or after an upgrade)
    app()
