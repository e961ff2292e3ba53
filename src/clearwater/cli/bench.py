"""``clearwater bench``: every method over datasets; results, the thesis tables, report.html."""

from __future__ import annotations

import time
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

from ..metrics import UCIQE_VARIANTS, UIQM_VARIANTS
from ._common import check_output_folder, fail, parse_size


def register(app: typer.Typer) -> None:
    """Add ``bench`` to the app."""

    @app.command("bench")
    def bench_cmd(
        datasets: list[Path] = typer.Argument(
            ...,
            metavar="DATASET",
            help="Dataset folders (images, raw/+reference/, UIEB, LSUI or EUVP layouts) or video files "
            "(consecutive frames are sampled).",
        ),
        outdir: Path = typer.Option(..., "-o", "--output", help="Folder for results, tables, images and report.html."),
        methods: str = typer.Option("all", "--methods", "-m", help="Comma-separated method names, or 'all'."),
        reference: Path | None = typer.Option(
            None, "--reference", help="Reference folder (paired by file stem) for the datasets."
        ),
        resize: str | None = typer.Option(
            None, "--resize", help="Resize every image to WxH before enhancing and scoring."
        ),
        workers: int = typer.Option(1, "--workers", "-j", min=1, help="Parallel worker processes."),
        uiqm_variant: str = typer.Option(
            "funiegan", "--uiqm-variant", help=f"UIQM variant: one of {', '.join(UIQM_VARIANTS)}."
        ),
        uciqe_variant: str = typer.Option(
            "matlab", "--uciqe-variant", help=f"UCIQE variant: one of {', '.join(UCIQE_VARIANTS)}."
        ),
        features: bool = typer.Option(
            True, "--features/--no-features", help="Count ORB/SIFT homography inliers (navigation proxy)."
        ),
        scheduler: str | None = typer.Option(
            None, "--scheduler", help="Run on Dask, a record a task: tcp://HOST:PORT or local:N."
        ),
    ) -> None:
        """Run methods over datasets and write results.csv, summary.csv, the thesis tables and report.html."""
        from ..bench.datasets import VIDEO_SUFFIXES, find_dataset, video_dataset
        from ..bench.report import write_report
        from ..bench.runner import RunSettings, make_jobs, run_jobs
        from ..bench.tables import summarise, thesis_tables, tidy_rows, write_csv, write_markdown
        from ..methods import get_method, method_names

        size = parse_size(resize, option="--resize") if resize else None
        check_output_folder(outdir)
        names = method_names() if methods.strip() == "all" else [m.strip() for m in methods.split(",") if m.strip()]
        if not names:
            raise fail(f"--methods: no method named in {methods!r}; give names separated by commas, or 'all'")
        for option, value, valid in (
            ("--uiqm-variant", uiqm_variant, UIQM_VARIANTS),
            ("--uciqe-variant", uciqe_variant, UCIQE_VARIANTS),
        ):
            if value not in valid:
                raise fail(f"{option}: expected one of {', '.join(valid)}, got {value!r}")
        try:
            for n in names:
                get_method(n)
            found = [
                video_dataset(d, outdir / "frames" / d.stem)
                if d.suffix.lower() in VIDEO_SUFFIXES
                else find_dataset(d, reference=reference)
                for d in datasets
            ]
        except (ValueError, FileNotFoundError) as exc:
            raise fail(str(exc)) from None
        seen = {}
        for ds in found:  # two folders both called "raw" must not share a cache
            if ds.name in seen:
                raise fail(f"two datasets are both named {ds.name!r} ({seen[ds.name]} and {ds.root}); rename one")
            seen[ds.name] = ds.root
        for ds in found:
            if ds.layout == "video":
                continue
            if outdir.resolve() == ds.root.resolve() or ds.root.resolve() in outdir.resolve().parents:
                raise fail(f"-o {outdir} lies inside the dataset {ds.root}; choose a folder outside the data")
        outdir.mkdir(parents=True, exist_ok=True)
        settings = RunSettings(
            outdir=outdir, resize=size, uiqm_variant=uiqm_variant, uciqe_variant=uciqe_variant, features=features
        )
        jobs = make_jobs(found, names)
        err = Console(stderr=True, soft_wrap=True)
        t0 = time.perf_counter()
        with Progress(
            TextColumn("[bold]bench[/]"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.description}"),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
            console=err,
            transient=False,
        ) as bar:
            task = bar.add_task("", total=len(jobs))

            def tick(job):
                bar.update(task, advance=1, description=f"{job.dataset}/{job.method}")

            if scheduler is None:
                records, failures = run_jobs(jobs, settings, workers=workers, progress=tick)
            else:
                from ..cluster.cli import cluster_client

                with cluster_client(scheduler, err) as client:
                    records, failures = run_jobs(jobs, settings, progress=tick, client=client)
        wall = time.perf_counter() - t0
        rows = tidy_rows(records)
        summary = summarise(rows)
        write_csv(outdir / "results.csv", rows, ["dataset", "image", "method", "metric", "value"])
        write_csv(
            outdir / "summary.csv",
            summary,
            ["dataset", "method", "metric", "mean", "std", "median", "count", "left_out"],
        )
        titles = {
            "timing": "Timing (thesis Table 7.x)",
            "quality_originals": "Quality of the original images",
            "quality_enhanced": "Quality of the enhanced images",
        }
        for key, (trows, cols) in thesis_tables(summary).items():
            write_csv(outdir / f"{key}.csv", trows, cols)
            write_markdown(outdir / f"{key}.md", titles[key], trows, cols)
        report = write_report(outdir, records, summary, datasets=found, settings=settings, failures=failures)

        table = Table(title=f"time per method ({wall:.0f} s wall, {workers} worker(s))")
        table.add_column("dataset")
        table.add_column("method", style="cyan")
        table.add_column("ms / image", justify="right")
        table.add_column("ms / MP", justify="right")
        for trow in thesis_tables(summary)["timing"][0]:
            table.add_row(
                trow["dataset"], trow["method"], f"{trow['ms_per_image']:.1f}", f"{(trow['ms_per_megapixel'] or 0):.1f}"
            )
        Console().print(table)
        typer.echo(f"report: {report.resolve()}")
        if failures:
            err.print(f"[bold red]{len(failures)} failure(s):[/]")
            for f in failures:
                err.print(f"  {f}", highlight=False, markup=False)  # "[method]" is text, not a style
            raise typer.Exit(1)
