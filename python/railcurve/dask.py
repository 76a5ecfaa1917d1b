"""Distribute railcurve studies over a Dask cluster.

Any ``distributed.Client`` works: a ``LocalCluster`` on one machine, or a scheduler that runs
elsewhere (``Client("tcp://scheduler-host:8786")``; start one with ``dask scheduler`` and
workers with ``dask worker tcp://scheduler-host:8786 --nthreads 1`` on every node, each with
this package installed). A study is cut into the library's own tasks — 16 warm-started grid
points of one curve for a sweep, one realisation for a roughness study — which depend on
nothing but their inputs, so the gathered table is bit for bit the one that
:meth:`railcurve.Model.sweep` / :meth:`railcurve.Model.roughness` compute on one machine.

    >>> from distributed import Client, LocalCluster
    >>> import railcurve as rc, railcurve.dask as rcd
    >>> client = Client(LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1"))
    >>> s = rcd.sweep(client, rc.Model("conventional"), "k_px=1e4 lbf/ft:1e7 lbf/ft:50", log=True)
    >>> s.to_pandas()

Workers receive the model as plain data (its set-up JSON, with a model file's source text), so
they need neither the files nor the caller's working directory.
"""

from __future__ import annotations

import json
from typing import Any, List, Optional, Sequence, Tuple

from . import Model, Roughness, Sweep, _core

__all__ = ["sweep", "roughness"]


def _sweep_job(setup_json: str, vary_json: str, curves_json: str, tasks_json: str) -> str:
    from railcurve import _core as core

    return core.sweep_run(setup_json, vary_json, curves_json, tasks_json)


def _roughness_job(setup_json: str, study_json: str, indices: List[int]) -> str:
    from railcurve import _core as core

    return core.roughness_run(setup_json, study_json, indices)


def _chunks(items: Sequence[Any], size: int) -> List[List[Any]]:
    if size < 1:
        from . import InputError

        raise InputError(f"tasks_per_job = {size}: give 1 or more")
    return [list(items[i : i + size]) for i in range(0, len(items), size)]


def sweep(
    client: Any,
    model: Model,
    vary: str,
    log: bool = False,
    *,
    tasks_per_job: Optional[int] = None,
    **kw: Any,
) -> Sweep:
    """:meth:`railcurve.Model.sweep` on a Dask cluster: the sweep's tasks (``tasks_per_job``
    of them per Dask job; default about eight jobs per worker thread, since a Dask job costs
    about 2 ms and a task of 16 warm-started points a few) run on the workers of ``client``;
    the points are gathered and sorted into the same :class:`railcurve.Sweep`
    (``.to_pandas()`` for the table). The grouping does not change the numbers."""
    plan = model.sweep_plan(vary, log, **kw)
    if tasks_per_job is None:
        threads = max(1, sum(client.nthreads().values()))
        tasks_per_job = max(1, -(-len(plan["tasks"]) // (8 * threads)))
    vary_json, curves_json = json.dumps(plan["vary"]), json.dumps(plan["curves"])
    setup_f, vary_f, curves_f = client.scatter([model._json, vary_json, curves_json], broadcast=True, hash=False)
    jobs = _chunks(plan["tasks"], tasks_per_job)
    futures = [
        client.submit(_sweep_job, setup_f, vary_f, curves_f, json.dumps(j), pure=False)
        for j in jobs
    ]
    points = []
    for text in client.gather(futures):
        points.extend(json.loads(text))
    points.sort(key=lambda p: (p["curve"], p["index"]))
    return Sweep({**plan, "points": points})


def roughness(
    client: Any,
    model: Model,
    realisations: int = 64,
    fra_class: int = 4,
    mu_range: Optional[Tuple[float, float]] = None,
    seed: int = 1,
    *,
    realisations_per_job: int = 1,
    **entry_kw: Any,
) -> Roughness:
    """:meth:`railcurve.Model.roughness` on a Dask cluster: realisations run on the workers
    (``realisations_per_job`` per Dask job) and are summarised as on one machine."""
    study = model.roughness_study(realisations, fra_class, mu_range, seed, **entry_kw)
    study_json = json.dumps(study)
    setup_f, study_f = client.scatter([model._json, study_json], broadcast=True, hash=False)
    jobs = _chunks(list(range(study["realisations"])), realisations_per_job)
    futures = [client.submit(_roughness_job, setup_f, study_f, j, pure=False) for j in jobs]
    rs = []
    for text in client.gather(futures):
        rs.extend(json.loads(text))
    return Roughness(json.loads(_core.roughness_summary(study_json, json.dumps(rs))))
