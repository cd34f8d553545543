"""Run independent tasks serially or on Dask: local worker processes, or an existing
cluster's scheduler. Results come back in the tasks' order whatever the worker count, so a
run on a cluster gives exactly what a serial run gives."""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from typing import Any

from tqdm import tqdm

from ..errors import InputError


def _client(workers: int, scheduler: str | None, stack: ExitStack):
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return stack.enter_context(Client(scheduler, timeout="10s"))
        except (OSError, TimeoutError) as exc:
            raise InputError(f"cannot reach the Dask scheduler at {scheduler} ({exc})") from None
    cluster = stack.enter_context(
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,  # the planner is single-threaded numpy and GEOS: one per process
            processes=True,
            dashboard_address=None,
            host="127.0.0.1",
            silence_logs=logging.ERROR,  # a Ctrl-C cancels tasks: not worth a warning each
        )
    )
    return stack.enter_context(Client(cluster))


def run_tasks(
    function: Callable[[Any], Any],
    items: Sequence[Any],
    workers: int = 1,
    scheduler: str | None = None,
    progress: tqdm | None = None,
    on_result: Callable[[int, Any], None] | None = None,
) -> list:
    """``[function(item) for item in items]``: in this process when ``workers`` is 1 and no
    ``scheduler`` is given, else as Dask tasks on ``workers`` local processes or on the
    cluster at ``scheduler`` (``tcp://HOST:8786``). ``on_result(index, result)`` is called
    as each task finishes (in finishing order) and ``progress`` is advanced by one."""
    if workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}")
    workers = min(workers, len(items))  # a cluster for one task costs more than it saves
    results: list = [None] * len(items)

    def finished(index: int, result: Any) -> None:
        results[index] = result
        if on_result is not None:
            on_result(index, result)
        if progress is not None:
            progress.update(1)

    if scheduler is None and workers <= 1:
        for index, item in enumerate(items):
            finished(index, function(item))
        return results
    from dask.distributed import as_completed

    with ExitStack() as stack:
        client = _client(workers, scheduler, stack)
        futures = client.map(function, list(items), pure=False)
        position = {future.key: index for index, future in enumerate(futures)}
        for future in as_completed(futures):
            finished(position[future.key], future.result())
            future.release()
    return results
