"""Where sweep points train: a local process pool (default) or a Dask cluster sharing the run store.

Every point is a ``TrainConfig``; a worker trains it into the run store (``$SPT_DATA``, which on a
cluster must be a shared file system) and returns its record. The run lock keeps two workers off
the same run, stored runs are returned without training, and results do not depend on where a
point ran: a run's result is a function of its config alone.
"""
from __future__ import annotations

import os
import signal
import threading
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from concurrent.futures.process import BrokenProcessPool

from tqdm import tqdm  # plain text bars: no ipywidgets warning in notebooks, streamed by papermill

from spt.errors import SPTError
from spt.config import TrainConfig
from spt.training.train import parse_utc, retrains, train
from spt.store import RunStore, data_dir
from spt.data.datasets import load_or_make_splits, splits_stored
import torch

EXECUTORS = ("local", "dask")

_in_local_pool = False  # set in a local pool worker by its initializer


def _stop_worker(signum, frame):
    """A pool worker's first SIGTERM or SIGINT: ignore any further one (the parent's stop or a second Ctrl-C must not
    cut the unwinding short, or the run lock would stay) and unwind the point it trains."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    raise KeyboardInterrupt


def _pool_worker_init() -> None:
    """Signals sent to the sweep's whole process group (Ctrl-C in a terminal, ``kill -- -PGID``, a scheduler) stop a
    worker as cleanly as its parent's stop does: the point unwinds, and the worker ends instead of taking the next."""
    global _in_local_pool
    _in_local_pool = True
    signal.signal(signal.SIGTERM, _stop_worker)
    signal.signal(signal.SIGINT, _stop_worker)


_ONE_RUN = threading.Lock()  # one training per worker process, however many threads the worker runs tasks on


def train_point_alone(config: dict, data_root: str | None = None, threads: int = 0,
                      retrain_before: str | None = None, after: dict | None = None) -> dict:
    """``train_point`` behind this process's lock: a Dask worker started with ``--nthreads 4`` runs one point at a
    time (with every core), the other tasks waiting for it, instead of four trainings fighting for the cores.
    ``after`` (unused) is the parent's record: passing the parent's future makes Dask start this point after it."""
    with _ONE_RUN:
        return train_point(config, data_root, threads, retrain_before)


def train_point(config: dict, data_root: str | None = None, threads: int = 0, retrain_before: str | None = None) -> dict:
    """Train one point in this process (a pool or Dask worker) and return its run record (a stored run that
    finished before ``retrain_before`` is retrained)."""
    if data_root:
        os.environ["SPT_DATA"] = data_root
    if threads:
        torch.set_num_threads(threads)
    try:
        return train(TrainConfig.from_dict(config), progress=False, wandb_mode=os.environ.get("WANDB_MODE", "offline"),
                     retrain_before=retrain_before)
    except KeyboardInterrupt:
        if _in_local_pool:  # stopped: the run has unwound (lock gone, checkpoint kept); take no further point
            os._exit(130)
        raise


def local_layout(workers: int = 0, cores: int | None = None) -> tuple[int, int]:
    """(workers, threads per worker) for this machine: by default one worker using every core,
    since one SPT run already keeps all cores of a small machine busy."""
    cores = cores or os.cpu_count() or 1
    workers = max(1, min(workers or 1, cores))
    return workers, max(1, cores // workers)


def run_configs(configs, executor: str = "local", workers: int = 0, scheduler: str | None = None,
                scheduler_file: str | None = None, progress: bool = True, retrain_before: str | None = None,
                in_order: bool = False) -> list[dict]:
    """Train every config (duplicates once) and return their records in the order given. Runs start seed by seed
    (every point's first seed before any point's second), so a sweep stopped part-way has covered its whole grid;
    ``in_order``: in the order given (several sweeps' queues one after another). ``retrain_before`` (ISO date or
    time, UTC) retrains the stored runs that finished before it."""
    if executor not in EXECUTORS:
        raise SPTError(f"unknown executor {executor!r}; choose one of {', '.join(EXECUTORS)}")
    if retrain_before:
        parse_utc(retrain_before)  # a bad date fails here, before any worker starts
    unique = {}
    for cfg in configs if in_order else sorted(configs, key=lambda c: c.seed):  # stable: points keep their order
        unique.setdefault(cfg.run_name, cfg)
    root = str(data_dir())
    done = {}
    if executor == "dask":
        done = _run_dask(list(unique.values()), root, scheduler, scheduler_file, progress, retrain_before)
    else:
        done = _run_local(list(unique.values()), root, workers, progress, retrain_before)
    return [done[c.run_name] for c in configs]


def stages(configs: list) -> list[list]:
    """Configs in waves: a config fine-tuned from another config of the list waits for a later wave than its parent."""
    by_name = {c.run_name: c for c in configs}
    depth = {}

    def level(cfg, seen=()):
        if cfg.run_name not in depth:
            if cfg.run_name in seen:
                raise SPTError(f"the sweep's init_from references form a loop through {cfg.run_name}")
            parent = by_name.get(cfg.init_from)
            depth[cfg.run_name] = 0 if parent is None else level(parent, seen + (cfg.run_name,)) + 1
        return depth[cfg.run_name]
    waves = {}
    for c in configs:
        waves.setdefault(level(c), []).append(c)
    return [waves[k] for k in sorted(waves)]


def prepare_datasets(configs, root, progress: bool = False, retrain_before: str | None = None) -> list[str]:
    """Generate, once and in this process, the splits the configs still to train need and the store lacks (keys of
    those made). Without it the pool's workers, starting together, would each generate the same new dataset."""
    store, folder, made = RunStore(Path(root) / "runs"), Path(root) / "datasets", []
    for cfg in configs:
        if cfg.data.key in made or splits_stored(cfg.data, folder):
            continue
        if not retrains(store.record_by_name(cfg.run_name), retrain_before):
            continue
        load_or_make_splits(cfg.data, root=folder, progress=progress)
        made.append(cfg.data.key)
    return made


def next_ready(waiting: list, names: set, done: dict, free: int) -> list:
    """The first ``free`` configs of ``waiting`` (in the sweep's seed-by-seed order) whose parent in the sweep, if any,
    is done. Only as many as there are idle workers are handed out, so a point fine-tuned from another starts as soon
    as its parent is done instead of queueing behind every later seed of the points without one."""
    return [c for c in waiting if c.init_from not in names or c.init_from in done][:max(0, free)]


def _run_local(configs, root, workers, progress, retrain_before=None) -> dict:
    workers, threads = local_layout(workers)
    bar = tqdm(total=len(configs), desc="sweep", unit="run", disable=not progress)
    out = {}
    names = {c.run_name for c in configs}
    waiting = list(configs)  # a point fine-tuned from another point is submitted once its parent is done
    if workers == 1:  # in this process: progress of the run itself stays visible, tracebacks stay simple
        while waiting:
            ready = next_ready(waiting, names, out, 1)
            if not ready:
                raise SPTError(f"the sweep's init_from references form a loop through {waiting[0].run_name}")
            cfg = ready[0]
            waiting.remove(cfg)
            bar.set_postfix_str(cfg.run_name)
            out[cfg.run_name] = train(cfg, progress=progress, retrain_before=retrain_before)
            bar.update(1)
        bar.close()
        return out
    prepare_datasets(configs, root, progress, retrain_before)
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_pool_worker_init)
    try:
        futures = {}
        while waiting or futures:
            for c in next_ready(waiting, names, out, workers - len(futures)):
                futures[pool.submit(train_point, c.to_dict(), root, threads, retrain_before)] = c.run_name
                waiting.remove(c)
            if not futures:
                raise SPTError(f"the sweep's init_from references form a loop through {waiting[0].run_name}")
            f = next(as_completed(futures))
            try:
                out[futures.pop(f)] = f.result()
            except BrokenProcessPool:  # the handler below stops the other workers
                raise SPTError("a sweep worker ended before its point did (a signal to the worker, or out of memory); "
                               "its run resumes from its last checkpoint when the sweep is run again") from None
            bar.update(1)
    except BaseException:  # Ctrl-C, `kill`, a failed point: stop the workers too, not only this process
        stop_pool(pool)
        raise
    else:
        pool.shutdown()
    finally:
        bar.close()
    return out


def stop_pool(pool: ProcessPoolExecutor, grace: float = 30.0) -> None:
    """Cancel a pool's waiting points and stop its workers: each gets SIGTERM, so a training unwinds as on `kill`
    (its run lock goes; it resumes from its last checkpoint), and SIGKILL if it has not ended after ``grace`` s.
    Without this a stopped sweep's workers would go on training (a worker takes an interrupt for its task's
    failure and moves on to the next one)."""
    workers = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in workers:
        if proc.is_alive():
            proc.terminate()
    for proc in workers:
        proc.join(grace)
        if proc.is_alive():
            proc.kill()
            proc.join(5)


DASK_TIMEOUT = "20s"  # every connection to a scheduler gives up after this


def _run_dask(configs, root, scheduler, scheduler_file, progress, retrain_before=None) -> dict:
    try:
        from dask.distributed import Client, as_completed as dask_completed  # only a cluster run loads Dask
    except ImportError:
        raise SPTError("the dask executor needs dask.distributed: pip install 'distributed'") from None
    if not scheduler and not scheduler_file:
        raise SPTError("--executor dask needs --scheduler tcp://HOST:PORT or --scheduler-file FILE")
    if scheduler_file and not Path(scheduler_file).is_file():
        raise SPTError(f"Dask scheduler file not found: {scheduler_file} (start the scheduler first, or give "
                       "--scheduler tcp://HOST:PORT)")
    try:
        client = (Client(scheduler_file=scheduler_file, timeout=DASK_TIMEOUT) if scheduler_file
                  else Client(scheduler, timeout=DASK_TIMEOUT))
    except (OSError, TimeoutError, ValueError) as e:
        raise SPTError(f"cannot reach the Dask scheduler {scheduler or scheduler_file}: {e}") from None
    try:
        # one submission: a fine-tuned point waits on its parent's future, so it starts once the parent is done, and
        # the priorities keep the sweep's seed-by-seed order among the points that are ready
        rank = {c.run_name: i for i, c in enumerate(configs)}
        by_name, futures = {}, {}
        for c in (c for stage in stages(configs) for c in stage):  # parents before their children
            by_name[c.run_name] = client.submit(train_point_alone, c.to_dict(), root, 0, retrain_before,
                                                after=by_name.get(c.init_from), key=f"spt-{c.run_name}",
                                                priority=len(configs) - rank[c.run_name], pure=False)
            futures[by_name[c.run_name]] = c.run_name
        out = {}
        bar = tqdm(total=len(configs), desc="sweep (dask)", unit="run", disable=not progress)
        for f in dask_completed(list(futures)):
            out[futures[f]] = f.result()
            bar.update(1)
        bar.close()
        return out
    finally:
        client.close()
