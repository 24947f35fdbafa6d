"""``rrvctl reproduce``: every study of the paper into a report folder."""

from __future__ import annotations

import argparse

from ._options import (
    Payload,
    Result,
    add_preset,
    add_scheduler,
    add_seed,
    add_workers,
    named_as_options,
)


def configure_reproduce(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--out",
        metavar="DIR",
        default="rrvctl-report",
        help="output folder (default ./rrvctl-report); finished studies are cached in it",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="fewer GA generations, coarser sweeps (three to four minutes on 2 idle cores; "
        "the full run about 12 minutes)",
    )
    add_preset(p, track_preset=False)
    add_seed(p, what="every random choice (GA, random track)")
    add_workers(p, default=None, what="for the GA and the sweeps")
    add_scheduler(p)
    p.add_argument(
        "--force",
        action="store_true",
        help="overwrite a report.md, report.html or results.json in --out that rrvctl did not "
        "write (or that was edited since)",
    )


def run_reproduce(args: argparse.Namespace) -> Result:
    from ..reproduce import reproduce  # checks --out before any study

    options = {"out": "--out", "preset": "--preset", "scheduler": "--scheduler"}
    with named_as_options(options):
        report = reproduce(
            args.out,
            preset=args.preset,
            quick=args.quick,
            seed=args.seed,
            workers=1 if args.scheduler else args.workers,
            scheduler=args.scheduler,
            force=args.force,
        )
    cached = sum(r.cached for r in report.studies.values())
    payload = {
        "n_studies": len(report.studies),
        "n_cached": cached,
        "run_time_s": report.run_time_s,
        "report_md": str(report.report_md),
        "report_html": str(report.report_html),
        "results_json": str(report.results_json),
    }

    def text(p: Payload) -> str:
        return (
            f"rrvctl reproduce: {p['n_studies']} studies ({p['n_cached']} from the cache) in "
            f"{p['run_time_s']:.0f} s\nreport: {p['report_md']}\n        {p['report_html']}\n"
            f"        {p['results_json']}\n"
        )

    return payload, text
