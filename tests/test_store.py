"""The result stores: cached records recomputed only when stale, CSVs written only when they change."""
import pandas as pd

from spt.store import cached_json, read_json, write_if_changed


def test_a_cached_record_is_reused_while_current_and_recomputed_when_not(tmp_path):
    path, calls = tmp_path / "evals" / "x.json", []

    def compute(value):
        calls.append(value)
        return dict(key=value, rows=[value])
    first = cached_json(path, lambda: compute(1), lambda r: r.get("key") == 1)
    assert first["rows"] == [1] and "git_commit" in first and "spt_version" in read_json(path)
    assert cached_json(path, lambda: compute(1), lambda r: r.get("key") == 1)["rows"] == [1] and calls == [1]
    assert cached_json(path, lambda: compute(2), lambda r: r.get("key") == 2)["rows"] == [2] and calls == [1, 2]
    assert cached_json(path, lambda: compute(3), force=True)["rows"] == [3]
    assert read_json(path)["key"] == 3


def test_a_sweep_table_is_written_only_when_its_text_changes(tmp_path):
    path = tmp_path / "sweeps" / "s.csv"
    df = pd.DataFrame({"a": [1, 2]})
    assert write_if_changed(df, path) is True
    mtime = path.stat().st_mtime_ns
    assert write_if_changed(df, path) is False and path.stat().st_mtime_ns == mtime
    assert write_if_changed(pd.DataFrame({"a": [1, 3]}), path) is True
