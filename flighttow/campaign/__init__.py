"""Campaigns: Monte Carlo and grid studies of closed-loop flights on Dask.

A spec (TOML: ``[base]`` ``simulate`` options, ``[grid]`` lists or ranges, ``[random]``
distributions with ``n`` and ``seed``; ``spec``) expands into runs keyed by the hash of their
options; ``run_campaign`` flies the runs not yet stored on a Dask cluster (a LocalCluster of
process workers, or a scheduler's workers; ``engine``), one ``Mission`` each (``runner``), and
stores one Parquet row per run as it arrives (``store``); ``report`` tabulates and plots the
envelope. Only ``engine`` imports dask; the physics is ``flighttow.flight.mission``'s.

Python::

    from flighttow.campaign import run_campaign
    summary = run_campaign("examples/campaign_wind.toml", out_dir="study", workers=2)

Tests: tests/test_campaign_spec.py (spec validation and expansion), tests/test_campaign.py
(worker loss, resume, scheduler against local cluster, refusals).
"""

from .engine import dask_client, dask_executor, run_campaign
from .report import report, summarise
from .runner import run_point
from .spec import CampaignSpec, Run, load_spec, parse_spec
from .store import METRICS, ResultStore

__all__ = ["CampaignSpec", "METRICS", "ResultStore", "Run", "dask_client", "dask_executor", "load_spec", "parse_spec",
           "report", "run_campaign", "run_point", "summarise"]
