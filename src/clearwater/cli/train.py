"""``clearwater train``: train the learned method's weights on folders of pairs."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TaskID, TextColumn, TimeRemainingColumn
from rich.table import Table

from ._common import check_output_file, fail


def register(app: typer.Typer) -> None:
    """Add ``train`` to the app."""

    @app.command("train")
    def train_cmd(
        pairs: list[Path] = typer.Argument(
            ..., help="folders of pairs (raw/ and reference/, or UIEB/LSUI/EUVP layouts)"
        ),
        output: Path = typer.Option(..., "--output", "-o", help="weights file to write (.npz)"),
        epochs: int = typer.Option(40, "--epochs", min=1, help="passes over the training examples"),
        seed: int = typer.Option(0, "--seed", help="seeds the split, the renders and the training"),
        init: str = typer.Option(None, "--init", help="fine-tune these weights (.npz; 'builtin' for the shipped ones)"),
        renders: float = typer.Option(1.0, "--renders", min=0.0, help="renders of each reference through water"),
        lamp_share: float = typer.Option(0.7, "--lamp-share", min=0.0, max=1.0, help="share of lamp-lit renders"),
        val_fraction: float = typer.Option(0.12, "--val-fraction", min=0.0, max=0.9, help="pairs held out"),
        size: int = typer.Option(144, "--size", min=16, help="side (px) the examples are resized to"),
        crop: int = typer.Option(128, "--crop", min=8, help="side (px) of the random training windows"),
        threads: int = typer.Option(2, "--threads", min=1, help="PyTorch threads"),
        manifest: Path = typer.Option(None, "--manifest", help="also write the list of training files (JSON)"),
    ) -> None:
        """Train the weights of `clearwater-net` on PAIRS; load them with --set model=PATH."""
        for folder in pairs:
            if not folder.is_dir():
                raise fail(f"{folder}: not a folder of pairs")
        check_output_file(output)
        if crop > size:
            raise typer.BadParameter(f"--crop {crop} is larger than --size {size}", param_hint="--crop")
        try:
            from ..train.fit import TrainConfig
            from ..train.recipe import Recipe, train
        except ImportError as exc:
            raise fail(str(exc)) from None
        recipe = Recipe(
            TrainConfig(epochs=epochs, seed=seed, crop=crop, threads=threads),
            size=size,
            renders_per_pair=renders,
            lamp_share=lamp_share,
            val_fraction=val_fraction,
        )
        console = Console(stderr=True)
        columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
        with Progress(*columns, console=console, transient=True) as bar:
            tasks: dict[str, TaskID] = {}

            def progress(stage: str, done: int, total: int) -> None:
                if stage not in tasks:
                    tasks[stage] = bar.add_task(stage, total=total)
                bar.update(tasks[stage], completed=done)

            try:
                result = train(
                    pairs,
                    output,
                    recipe,
                    init=("" if init == "builtin" else init),
                    manifest=manifest,
                    progress=progress,
                    log=lambda line: bar.console.print(line, highlight=False),
                )
            except (ValueError, FileNotFoundError) as exc:
                raise fail(str(exc)) from None
        console.print(
            f"wrote {result.output}: {result.train_pairs} training pairs, {result.examples} examples, "
            f"{result.seconds:.0f} s"
        )
        if not result.val_scores:
            console.print("no pairs were held out (--val-fraction 0)")
            return
        table = Table(title=f"held-out split ({result.val_pairs} pairs), PSNR dB at full resolution")
        for col in ("set", "pairs", "raw", "enhanced"):
            table.add_column(col, justify="left" if col == "set" else "right")
        by_set: dict[str, list[tuple[float, float]]] = {}
        for name, scores in result.val_scores.items():
            by_set.setdefault(name.split("/")[0], []).append(scores)
        for name, rows in sorted(by_set.items()):
            raw = sum(r[0] for r in rows) / len(rows)
            enh = sum(r[1] for r in rows) / len(rows)
            table.add_row(name, str(len(rows)), f"{raw:.2f}", f"{enh:.2f}")
        Console().print(table)
