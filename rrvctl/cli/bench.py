"""``rrvctl bench``: the performance benchmark."""

from __future__ import annotations

import argparse
import json

from ._options import Result, add_json, add_output_option, add_scheduler, add_workers


def configure_bench(p: argparse.ArgumentParser) -> None:
    add_json(p)
    p.add_argument(
        "--quick",
        action="store_true",
        help="short windows and a small GA (about 30 s on 2 idle cores, longer when they are "
        "shared; the full benchmark about 4 minutes)",
    )
    add_output_option(p, "--out", formats=("json",), help="also write the result as JSON")
    add_workers(p, default=2, what="of the parallel GA case")
    add_scheduler(p)


def run_bench(args: argparse.Namespace) -> Result:
    from .._io import write_text_atomic
    from ..bench import format_table, run_benchmark

    result = run_benchmark(quick=args.quick, workers=args.workers, scheduler=args.scheduler)
    if args.out:
        write_text_atomic(args.out, json.dumps(result, indent=2) + "\n")
    return result, format_table
