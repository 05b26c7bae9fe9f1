"""What several test files share: the smallest model and data that still train and score in a second."""
import pandas as pd

# data and an SPT small enough for a test; each file adds what its tests vary (epochs, widths of the baselines)
TINY_MODEL = dict(num_train=48, num_val=16, num_test=16, d_model=16, heads=2, layers=1, ff=32, batch_size=16)
# one training run of a tiny SPT in a few seconds (a chapter's or a report's run in its tests)
TINY_RUN = dict(num_train=32, num_val=8, num_test=8, d_model=16, heads=2, layers=1, ff=32, batch_size=16, epochs=1)


def run_spt(capsys, *args) -> tuple[int, str, str]:
    """``spt ARGS`` in this process, as the console script runs it: (exit status, stdout, stderr). A subprocess would
    pay torch's import (seconds) per call; ``test_user_loop`` runs the real entry point once."""
    from spt.cli import main
    try:
        code = main([str(a) for a in args])
    except SystemExit as stop:  # argparse: --help, bad choices
        code = stop.code if isinstance(stop.code, int) else 1
    out, err = capsys.readouterr()
    return code or 0, out, err


def fine_tuned_curves():
    """Two seeds of SPT fine-tuned after a 40-minute first stage: evaluations at 5, 15 and 30 minutes of their own."""
    return pd.DataFrame([dict(planner="SPT", seed=s, index=i, stage_minutes=t, cpu_minutes=40 + t,
                              action_accuracy=90.0, hard_action_accuracy=v, pct_opt=90.0)
                         for s, series in ((0, [(5.1, 50), (15.2, 70), (30.1, 71)]),
                                           (1, [(5.2, 54), (15.1, 74), (30.2, 75)]))
                         for i, (t, v) in enumerate(series)])

