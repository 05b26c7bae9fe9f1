import os

import numpy as np
import pytest

os.environ.setdefault("WANDB_MODE", "disabled")


@pytest.fixture
def rng():
    return np.random.default_rng(1234)


@pytest.fixture
def tmp_data(tmp_path, monkeypatch):
    """Point the package's data folder (datasets, runs) at a temporary directory."""
    monkeypatch.setenv("SPT_DATA", str(tmp_path / "data"))
    return tmp_path / "data"
