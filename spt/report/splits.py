"""The data chapter's table of test splits against fresh draws of their generators."""
from __future__ import annotations

import pandas as pd

from spt.evaluation.splits import fresh_draw_score, split_descriptions
from spt.paper import SETTING_LABELS
from spt.runs.plan import table1_configs
from spt.store import RunStore


def split_table(profile: str = "cpu") -> pd.DataFrame:
    """One row per Table 1 setting: the test split's maps, what removing training duplicates took out, and the
    split's shares beside those of the draw it was cut from."""
    rows = []
    for r in split_descriptions(profile):
        s, d = r["split"], r["draw"]
        rows.append({"setting": SETTING_LABELS[(r["task"], r["map_size"])],
                     "test maps": s["maps"],
                     "removed as training duplicates": r["removed"],
                     "of them obstacle-free": r["removed_obstacle_free"],
                     "obstacle cells, split / draw (%)": f"{s['obstacle cells (%)']:.1f} / {d['obstacle cells (%)']:.1f}",
                     "hard cells, split / draw (%)": f"{s['hard cells (% of counted)']:.2f} / "
                                                     f"{d['hard cells (% of counted)']:.2f}",
                     "unreachable, split / draw (%)": f"{s['unreachable free cells (%)']:.2f} / "
                                                      f"{d['unreachable free cells (%)']:.2f}"})
    return pd.DataFrame(rows)


def fresh_draw_table(profile: str = "cpu") -> pd.DataFrame:
    """The headline SPT cells (the profile's Table 1 SPT runs) on their test split and on a fresh draw."""
    store, rows = RunStore(), []
    for cfg in table1_configs(profile, models=("spt",)):
        rec = store.record(cfg)
        if rec is None or rec["status"] != "complete":
            rows.append({"setting": SETTING_LABELS[(cfg.task, cfg.map_size)], "action, split": "not run at this profile"})
            continue
        r = fresh_draw_score(cfg.run_name, profile)
        s, f = r["split"], r["fresh"]
        rows.append({"setting": SETTING_LABELS[(cfg.task, cfg.map_size)],
                     "action %, split / fresh": f"{s['action_accuracy']:.2f} / {f['action_accuracy']:.2f}",
                     "hard-cell %, split / fresh": f"{s['hard_action_accuracy']:.2f} / {f['hard_action_accuracy']:.2f}",
                     "%Opt, split / fresh": f"{s['pct_opt']:.2f} / {f['pct_opt']:.2f}",
                     "hard-cell share %, split / fresh": f"{s['hard_cell_share']:.2f} / {f['hard_cell_share']:.2f}"})
    return pd.DataFrame(rows)
