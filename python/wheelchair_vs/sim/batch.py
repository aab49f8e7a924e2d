"""Batches of simulator draws: in parallel processes, with a progress bar over draws, resumable.

``run_batch(fn, tasks, jobs, cache_dir, progress)`` calls ``fn(task)`` for every task (a JSON-able dict that
names the draw completely) and returns the results in task order. Each result is written to
``cache_dir/<key>.json`` as soon as it is done, ``key`` a hash of the task; a batch run again with the same
output folder reads the finished draws back instead of running them, so an interrupted batch resumes where it
stopped, and a changed task (another seed, law, width) is never mistaken for a finished one.

``jobs`` > 1 uses a ``concurrent.futures.ProcessPoolExecutor`` (the standard library's pool, no home-made
scheduler); each worker runs OpenCV on one thread so that N jobs use N cores. ``fn`` must be a module-level
function (it is pickled by name).
"""
from __future__ import annotations

import hashlib
import json
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Callable, Optional

__all__ = ["run_batch", "task_key", "default_jobs"]


def default_jobs() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def task_key(task: dict) -> str:
    text = json.dumps(task, sort_keys=True, default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def _worker_init() -> None:
    from .. import set_num_threads
    set_num_threads(1)


def run_batch(fn: Callable[[dict], dict], tasks: list, jobs: int = 1, cache_dir: Optional[Path] = None,
              progress: Optional[Callable[[dict, dict], None]] = None) -> list:
    if jobs < 1:
        raise ValueError(f"jobs = {jobs} must be >= 1")
    results: list = [None] * len(tasks)
    todo = []
    cache = Path(cache_dir) if cache_dir is not None else None
    if cache is not None:
        cache.mkdir(parents=True, exist_ok=True)
    for i, task in enumerate(tasks):
        path = cache / f"{task_key(task)}.json" if cache is not None else None
        if path is not None and path.is_file():
            try:
                doc = json.loads(path.read_text())
                if doc.get("task") == json.loads(json.dumps(task, default=str)):
                    results[i] = doc["result"]
                    if progress is not None:
                        progress(task, results[i])
                    continue
            except (ValueError, KeyError):
                pass  # a half-written file from an interrupted run: run the draw again
        todo.append(i)

    def done(i: int, result: dict) -> None:
        results[i] = result
        if cache is not None:
            path = cache / f"{task_key(tasks[i])}.json"
            tmp = path.with_suffix(".tmp")
            tmp.write_text(json.dumps({"task": tasks[i], "result": result}, default=str, allow_nan=True))
            tmp.replace(path)  # atomic: an interruption leaves the old file or none
        if progress is not None:
            progress(tasks[i], result)

    if jobs == 1 or len(todo) <= 1:
        for i in todo:
            done(i, fn(tasks[i]))
        return results
    with ProcessPoolExecutor(max_workers=min(jobs, len(todo)), initializer=_worker_init) as pool:
        futures = {pool.submit(fn, tasks[i]): i for i in todo}
        for fut in as_completed(futures):
            done(futures[fut], fut.result())
    return results
