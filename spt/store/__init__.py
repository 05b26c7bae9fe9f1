"""Everything the project writes to disk, in one place.

Under ``data/`` (or ``$SPT_DATA``)::

    runs/<name>/     run.json (config, data hashes, code version, history, test metrics), best.pt, state.pt
    evals/           scores of predictors and runs on test splits, and the analyses built on them
    bench/           benchmark results, with the machine they ran on
    sweeps/          one CSV per sweep file, a row per point
    datasets/        generated map splits (not committed), observations/ rendered views (not committed)

Every file is written atomically (``spt.fileio``, the primitives below this package, which the datasets use too); runs are locked while trained (``runs.RunLock``) and read
back as typed records (``records.RunRecord``, ``records.Status``).
"""
from spt.fileio import (FILE_MODE, ROOT, atomic_write, data_dir, load_torch, read_json,  # noqa: F401
                     remove_stale_temporaries, save_torch, write_json)
from spt.store.records import FINISHED, RunRecord, Status  # noqa: F401
from spt.store.results import (cached_json, eval_folder, load_bench, save_bench, sweep_folder,  # noqa: F401
                      write_if_changed)
from spt.store.runs import RunLock, RunStore, code_segments, code_version  # noqa: F401
