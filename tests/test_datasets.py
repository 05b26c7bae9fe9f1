import numpy as np
import pytest

from spt.data.datasets import DataConfig, generate, load, make_splits, save
from spt.errors import SPTError


def test_save_load_roundtrip(tmp_path):
    d = generate("manip", 18, 20, 1, progress=False)
    p = save(d, tmp_path / "m.npz")
    e = load(p)
    assert e.sha256 == d.sha256 and e.wrap and e.manifest["task"] == "manip"
    np.testing.assert_array_equal(e.labels, d.labels)
    assert not list(tmp_path.glob("*.tmp"))


def test_missing_corrupt_and_tampered_files(tmp_path):
    with pytest.raises(SPTError, match="not found"):
        load(tmp_path / "nope.npz")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file")
    with pytest.raises(SPTError, match="corrupt"):
        load(bad)
    d = generate("nav", 15, 10, 1, progress=False)
    d.labels[0, 0, 0] += 1  # edit after hashing
    save(d, tmp_path / "t.npz")
    with pytest.raises(SPTError, match="hash"):
        load(tmp_path / "t.npz")


def test_splits_are_independent_and_deduplicated():
    # 5x5 maps with no obstacles: only 25 distinct (map, goal) pairs, so test overlaps train
    splits = make_splits(DataConfig("nav", 5, 0, 200, 50, 50, seed=3), progress=False)
    assert len(splits["train"]) == 200
    assert splits["test"].manifest["removed_duplicates"] == 50 and len(splits["test"]) == 0
    splits = make_splits(DataConfig("nav", 15, 5, 300, 100, 100, seed=3), progress=False)
    assert splits["train"].sha256 != splits["test"].sha256
    assert len(splits["test"]) == 100 - splits["test"].manifest["removed_duplicates"]


def test_bad_generator_arguments():
    with pytest.raises(SPTError):
        generate("nav", 4, 10, 0)
    with pytest.raises(SPTError):
        generate("forest", 15, 10, 0)
    with pytest.raises(SPTError):
        DataConfig(num_train=-1)


def test_wrong_shapes_are_named(tmp_path):
    d = generate("nav", 15, 10, 1, progress=False)
    d.manifest["num"] = 11  # the manifest no longer matches the arrays
    save(d, tmp_path / "s.npz")
    with pytest.raises(SPTError, match="obstacles has shape"):
        load(tmp_path / "s.npz")


def test_the_data_chapters_statistics_are_drawn_once_and_read_back_in_order(tmp_data):
    from spt.report.analysis import dataset_statistics
    from spt.store import eval_folder
    settings = (("nav", 15), ("manip", 18))
    first = dataset_statistics(20, 3, settings)
    assert list(first.index) == ["Nav M=15", "Manip M=18"] and list(first.columns)[0] == "maps"
    assert first["maps"].tolist() == [20, 20] and first["maps"].dtype.kind == "i"
    path = eval_folder() / "dataset-statistics-n20-s3.json"
    assert path.is_file()
    assert dataset_statistics(20, 3, settings).equals(first)  # read back, not redrawn
    assert list(dataset_statistics(20, 3, settings[:1]).index) == ["Nav M=15"]  # other settings: drawn anew


def test_the_mean_distance_baseline_is_the_test_splits_variance_and_is_read_back_without_the_data(tmp_data, monkeypatch):
    import spt.evaluation.splits as splits
    from spt.data.datasets import load_or_make_splits
    cfg = DataConfig(task="manip", map_size=7, num_train=16, num_val=4, num_test=8)
    test = load_or_make_splits(cfg, root=tmp_data / "datasets", progress=False)["test"]
    reach = test.labels[test.labels >= 0].astype(float)
    assert splits.mean_distance_mse(cfg) == pytest.approx(reach.var())
    monkeypatch.setattr(splits, "load_or_make_splits", lambda *a, **k: pytest.fail("regenerated the splits"))
    assert splits.mean_distance_mse(cfg) == pytest.approx(reach.var())  # from data/evals
    other = DataConfig(task="manip", map_size=7, num_train=16, num_val=4, num_test=8, seed=1)
    with pytest.raises(pytest.fail.Exception):
        splits.mean_distance_mse(other)  # another split is not answered from this one's record
