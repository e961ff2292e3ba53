"""``clearwater methods``: every method with its description, citation and parameters."""

from __future__ import annotations

import json

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..api import DEFAULT_METHOD
from ..methods import all_methods, get_method
from ._common import fail


def register(app: typer.Typer) -> None:
    """Add ``methods`` to the app."""

    @app.command("methods")
    def methods_cmd(
        names: list[str] | None = typer.Argument(None, metavar="NAME", help="Methods to show (default: all)."),
        fmt: str = typer.Option("table", "--format", help="Output format: table or json."),
    ) -> None:
        """List every method (or the NAMEs given): description, citation, parameters with defaults."""
        if fmt not in ("table", "json"):
            raise typer.BadParameter(f"expected table or json, got {fmt!r}", param_hint="--format")
        if names:
            items = []
            for n in names:
                try:
                    items.append(get_method(n))
                except ValueError as exc:  # unknown name: the message lists close matches
                    raise fail(str(exc)) from None
        else:
            items = all_methods()
        if fmt == "json":
            rows = [
                {
                    "name": m.name,
                    "family": m.family,
                    "summary": m.summary,
                    "citation": m.citation,
                    "default": m.name == DEFAULT_METHOD,
                    "params": {p.name: p.default for p in m.params},
                }
                for m in items
            ]
            typer.echo(json.dumps(rows, indent=2))
            return
        table = Table(title="clearwater methods", show_lines=True)
        table.add_column("method", style="bold cyan", no_wrap=True)
        table.add_column("what it does / citation")
        table.add_column("parameters (default)")
        for m in items:
            name = m.name + (" (default)" if m.name == DEFAULT_METHOD else "")
            params = "\n".join(p.describe() for p in m.params) or "-"
            table.add_row(name, f"{escape(m.summary)}\n[dim]{escape(m.citation)}[/]", escape(params))
        Console().print(table)
