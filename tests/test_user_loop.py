"""The user's loop: what a new user types, and what they should see."""
import json
import subprocess
import sys

import pytest

from spt.cli import main
from helpers import TINY_RUN


def run_cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_help_loads_no_torch_and_version_is_printed():
    code = ("import sys, spt.cli; p = spt.cli.build_parser(); "
            "assert 'torch' not in sys.modules and 'numpy' not in sys.modules, sorted(sys.modules)")
    subprocess.run([sys.executable, "-c", code], check=True)
    out = subprocess.run([sys.executable, "-m", "spt", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.startswith("spt ")


def test_help_shows_no_meaningless_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["generate", "--help"])
    text = capsys.readouterr().out
    assert "(default: None)" not in text and "(default: False)" not in text and "(default: 0)" in text


def test_runs_filter_sort_and_json(tmp_data, capsys):
    from spt.recipes import make_config
    from spt.store import RunStore
    from spt.training.train import train
    tiny = dict(TINY_RUN)
    for seed in (0, 1):
        train(make_config("nav", 7, "smoke", seed=seed, overrides=tiny), RunStore(tmp_data / "runs"), progress=False)
    code, out, _ = run_cli(capsys, "runs", "--model", "spt", "--size", "7", "--json")
    assert code == 0 and len(json.loads(out)) == 2
    code, out, _ = run_cli(capsys, "runs", "--model", "vin")
    assert code == 0 and "no runs match" in out
    code, out, _ = run_cli(capsys, "runs", "--sort", "hard", "--limit", "1")
    assert code == 0 and len(out.strip().splitlines()) == 2


def test_re_executing_a_chapter_that_would_train_says_so_and_stops(tmp_data, capsys):
    code, _, err = run_cli(capsys, "book", "execute", "--chapter", "models", "--profile", "smoke", "-p", "MAP_SIZE", "9")
    assert code == 2 and "would first train" in err and "--train" in err and ("minutes" in err or "time" in err)
    assert not (tmp_data / "runs").exists()


def test_what_a_chapter_trains_is_trained_before_any_chapter_starts(tmp_data, monkeypatch, tmp_path):
    """Chapters execute at once, and the mapping chapter plans through the run the models chapter trains: the run is
    trained before the first chapter starts, not inside the models chapter beside the others."""
    import spt.book as book
    import spt.training.train as training
    events = []
    monkeypatch.setattr(training, "train", lambda cfg, **kw: events.append(("train", cfg.run_name)))
    monkeypatch.setattr(book, "execute_chapter", lambda ch, params, target, progress=False: events.append(("run", ch)))
    book.execute("smoke", chapters=["mapping", "models"], parameters={}, train=True, jobs=2)
    assert events[0][0] == "train" and sorted(e[1] for e in events[1:]) == ["mapping", "models"]
    assert events[0][1] == book.make_config("nav", 15, "smoke", "spt", 0).run_name


def test_progress_bars_are_stripped_from_saved_outputs():
    from spt.book import is_progress_noise
    bar = {"output_type": "stream", "name": "stderr", "text": "spt-x:  40%|████      | 4/10 [00:01<00:02, 2.0step/s]\r"}
    assert is_progress_noise(bar)
    assert is_progress_noise({"output_type": "stream", "name": "stderr", "text": "pybullet build time: Jan 1 2026\n"})
    assert not is_progress_noise({"output_type": "stream", "name": "stderr", "text": "spt: warning: something real\n"})
    assert not is_progress_noise({"output_type": "stream", "name": "stdout", "text": "50%|██ 1/2\n"})


def test_the_book_kernel_logs_errors_only(tmp_path):
    from spt.kernel_quiet import FLAG, quiet_kernel
    spec = tmp_path / "share" / "jupyter" / "kernels" / "python3" / "kernel.json"
    spec.parent.mkdir(parents=True)
    spec.write_text(json.dumps({"argv": ["python", "-m", "ipykernel_launcher", "-f", "{connection_file}"]}))
    quiet_kernel(tmp_path)
    quiet_kernel(tmp_path)  # idempotent
    assert json.loads(spec.read_text())["argv"].count(FLAG) == 1


def test_each_profile_builds_into_its_own_folder():
    text = subprocess.run(["make", "-n", "book-html", "PROFILE=smoke"], capture_output=True, text=True,
                          cwd=__import__("spt.fileio", fromlist=["ROOT"]).ROOT).stdout
    assert "--path-output _build/smoke" in text
    lab = subprocess.run(["make", "-n", "lab"], capture_output=True, text=True,
                         cwd=__import__("spt.fileio", fromlist=["ROOT"]).ROOT).stdout
    assert "--allow-root" in lab
