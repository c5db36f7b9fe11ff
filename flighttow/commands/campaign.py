"""``flighttow campaign``: a study of many ``simulate`` flights on Dask (flighttow.campaign).

``flighttow campaign SPEC.toml [--workers N | --scheduler ADDR] [--out DIR]`` runs every point
of the spec not yet in ``DIR/results`` (one Parquet file per run), then prints the envelope
table and writes ``DIR/envelope.png`` and ``DIR/campaign.json``; ``flighttow campaign --report
DIR/results`` remakes the table and plots from the results alone. A bad spec is refused before
anything runs (exit 2, one line naming the key); runs that ``simulate`` refuses or that stop are
results, the study goes on.

JSON keys: runs_total, runs_executed, runs_skipped, ok, failed, refused, lost, results (the
results folder), varied, groups {option: [{value, runs, ok, failed, refused, <metric>_max}]},
failures, files, wall_s.
"""

from __future__ import annotations

from .common import add_command


def run(args) -> dict:
    """Run the study (or, with ``--report``, summarise a results folder); returns the summary."""
    from ..campaign import report, run_campaign
    from ..specs import check_int

    if args.report:
        if args.spec or args.scheduler or args.workers is not None:
            raise ValueError("--report: remakes the summary from RESULTS alone; give no SPEC, --workers or --scheduler")
        return report(args.report, args.out, plots=not args.no_plots)
    if not args.spec:
        raise ValueError("SPEC: give a campaign spec file (TOML), or --report RESULTS")
    if args.scheduler and args.workers is not None:
        raise ValueError("--workers: sizes the local cluster; with --scheduler the cluster's own workers run the study")
    workers = None if args.workers is None else check_int("workers", args.workers, 1, 256)
    return run_campaign(args.spec, out_dir=args.out, workers=workers, scheduler=args.scheduler, plots=not args.no_plots)


def table(res: dict) -> str:
    """The envelope table (flighttow.campaign.report.table)."""
    from ..campaign.report import table as campaign_table

    return campaign_table(res)


def register(sub):
    """Add the ``campaign`` sub-command."""
    p = add_command(
        sub, "campaign", "a study of many simulate flights (grids, random draws) on Dask",
        "Expand SPEC.toml ([base] simulate options, [grid] lists or {start, stop, step} ranges, [random] "
        "distributions with n and seed; keys are simulate's long options with _ for -) into runs, fly the ones "
        "not yet in OUT/results on a Dask cluster (a local cluster of --workers processes, or --scheduler's "
        "workers), store one Parquet row per run as it finishes (resumable: start it again to run only the "
        "missing points), and print the envelope table; OUT/envelope.png plots it.",
        run, table,
    )
    p.add_argument("spec", nargs="?", metavar="SPEC.toml", help="the campaign spec")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="study folder: results/, runs/, campaign.json, envelope.png (default: [campaign] out, or campaign-<name>)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the local Dask cluster, one thread each (default: one per core)")
    p.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="run on an existing Dask cluster: its scheduler's address, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--report", default=None, metavar="RESULTS", help="summarise a results folder (OUT/results) and plot it; runs nothing")
    p.add_argument("--no-plots", action="store_true", help="write no envelope.png")
    return p
