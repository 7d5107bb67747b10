"""Independent jobs on a backend: this machine's processes (``"local"``) or a Ray cluster (``"ray"``).

:func:`run_jobs` is the one place that fans work out; the BP-AR-HMM's chains
(:class:`~skilltransfer.segmentation.BPARHMM`, ``backend=``), parameter sweeps (:func:`sweep`) and batch
learning (:func:`learn_many`) go through it. Every job gets its inputs (seeds included) from the
caller, never from the worker's state, so both backends return the same results for the same seeds.

Ray (the optional extra ``[distributed]``): with ``RAY_ADDRESS`` set, or after the caller's own
``ray.init(address=...)``, jobs go to that cluster; otherwise a local Ray instance is started on this
machine (a few seconds) and kept for later calls.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from .validation import choice, positive_int

__all__ = ["BACKENDS", "learn_many", "run_jobs", "sweep"]

BACKENDS = ("local", "ray")


def _ray():
    try:
        import ray
    except ModuleNotFoundError:
        raise ModuleNotFoundError("backend='ray' needs Ray: pip install 'skilltransfer[distributed]'") from None
    if not ray.is_initialized():
        ray.init(address=os.environ.get("RAY_ADDRESS"), include_dashboard=False, log_to_driver=False,
                 ignore_reinit_error=True)
    return ray


def _apply(fn: Callable[[Any], Any], item: Any) -> Any:
    return fn(item)


def run_jobs(fn: Callable[[Any], Any], items: Iterable[Any], backend: str = "local", n_jobs: int | None = None,
             on_result: Callable[[int, Any], None] | None = None) -> list[Any]:
    """``[fn(item) for item in items]``, in the items' order, on ``backend``.

    ``fn`` must be picklable (a module-level function or a ``functools.partial`` of one). ``n_jobs``
    (local only): worker processes, default one per core, at most one per item; 1 runs in this process.
    ``on_result(i, result)`` is called as each result arrives, in the items' order (a progress bar).
    """
    backend = choice(backend, "backend", BACKENDS)
    items = list(items)
    results: list[Any] = []

    def arrived(result: Any) -> None:
        if on_result is not None:
            on_result(len(results), result)
        results.append(result)

    if backend == "ray":
        ray = _ray()
        remote = ray.remote(_apply)  # a module function: fn may be a partial or a callable object
        for ref in [remote.remote(fn, item) for item in items]:
            arrived(ray.get(ref))
        return results
    workers = min(len(items), os.cpu_count() or 1) if n_jobs is None else positive_int(n_jobs, "n_jobs")
    if workers <= 1 or len(items) <= 1:
        for item in items:
            arrived(fn(item))
        return results
    with ProcessPoolExecutor(max_workers=min(workers, len(items))) as pool:
        for result in pool.map(fn, items):
            arrived(result)
    return results


def sweep(fn: Callable[..., Any], grid: Mapping[str, Iterable[Any]], backend: str = "local",
          n_jobs: int | None = None) -> list[tuple[dict[str, Any], Any]]:
    """``fn(**params)`` for every combination of the ``grid``'s values: ``[(params, result), ...]`` in
    the grid's order (the last key varies fastest)."""
    if not isinstance(grid, Mapping) or not grid:
        raise ValueError(f"grid: expected a non-empty mapping of parameter name -> values, got {grid!r:.80}")
    keys = list(grid)
    combos = [dict(zip(keys, values)) for values in itertools.product(*(list(grid[k]) for k in keys))]
    if not combos:
        raise ValueError(f"grid: a parameter has no values: { {k: list(v) for k, v in grid.items()} }")
    results = run_jobs(_Call(fn), combos, backend, n_jobs)
    return list(zip(combos, results))


class _Call:
    """``fn(**params)`` as a picklable one-argument job."""

    def __init__(self, fn: Callable[..., Any]):
        self.fn = fn

    def __call__(self, params: dict[str, Any]) -> Any:
        return self.fn(**params)


def _learn_one(job: tuple[Any, str, dict[str, Any]]) -> Any:
    from .skills import learn

    demos, method, params = job
    return learn(demos, method, **params)


def learn_many(demosets: Mapping[str, Any], method: str, backend: str = "local", n_jobs: int | None = None,
               **params: Any) -> dict[str, Any]:
    """:func:`skilltransfer.skills.learn` of every DemoSet with one method: ``{name: Skill}``.

    ``params`` go to every learn call (a model's ``random_state`` among them, so both backends agree);
    each skill is named after its key unless ``name`` is given.
    """
    if not isinstance(demosets, Mapping) or not demosets:
        raise ValueError(f"demosets: expected a non-empty mapping of name -> DemoSet, got {type(demosets).__name__}")
    jobs = [(demos, method, {"name": name, **params}) for name, demos in demosets.items()]
    return dict(zip(demosets, run_jobs(_learn_one, jobs, backend, n_jobs)))
