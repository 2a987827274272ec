"""The tables of single runs and of what the runs recorded: each run's final evaluation, the imported
sub-policies' re-evaluation against their expected return and their sources, the runs that diverged, and where
the picker jobs' time went; and the warnings the report boxes above them.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from picker.report.data import StatsBundle, is_missing
from picker.report.formatting import Cell, Table, as_float, fmt, fmt_int, int_cell, num_cell, pct_cell, text_cell


def runs_table(stats: StatsBundle, kinds: tuple[str, ...], id_: str, title: str) -> Table | None:
    """Final evaluation of every run of the given kinds (one row per run: no aggregation)."""
    runs = stats["runs"]
    runs = runs[runs["kind"].isin(kinds)]
    if runs.empty:
        return None
    rows = [[text_cell(r["label"]), text_cell(r["scenario"]), int_cell(r["seed"]),
             Cell(f"{fmt(r['final_mean'])} ± {fmt(r['final_std'])}",
                  {"value": as_float(r["final_mean"]), "std": as_float(r["final_std"])}),
             int_cell(r["final_episodes"]),
             Cell(f"{fmt(r.get('last_curve_mean'))} ± {fmt(r.get('last_curve_std'))}",
                  {"value": as_float(r.get("last_curve_mean")), "std": as_float(r.get("last_curve_std"))})]
            for _, r in runs.sort_values(["label", "seed"]).iterrows()]
    return Table(id=id_, title=title,
                 caption=("Each run: final deterministic evaluation, mean ± std (ddof 0) over its episodes, and the "
                          "last curve point likewise; – where the run has no such evaluation."),
                 columns=["run", "scenario", "seed", "final return", "episodes", "last curve point"], rows=rows,
                 align="llrrrr")


def _within(value: Any) -> bool | None:
    """imports.csv's within_tolerance as True / False / None (no expected return), numpy bools included."""
    return None if is_missing(value) else bool(value)


def _tolerance_text(row: pd.Series) -> str:
    """"measured X, expected Y ± tol": the numbers behind an import's verdict, as imports.csv gives them."""
    return f"measured {fmt(row['measured_mean'])}, expected {fmt(row['expected_return'])} ± {fmt(row['tolerance'])}"


def import_warnings(stats: StatsBundle) -> list[str]:
    """One sentence per imported sub-policy whose re-evaluation is outside its tolerance (within_tolerance False)."""
    imports = stats["imports"]
    return [f"{r['name']} ({r['algo']}, {r['env']}): {_tolerance_text(r)} over {fmt_int(r['episodes'])} episodes. "
            f"The imported policy does not perform as its source says; check the source, its observation "
            f"normalisation and time feature before trusting results built on it."
            for _, r in imports.iterrows() if _within(r["within_tolerance"]) is False]


def _import_keys(imports: pd.DataFrame, r: pd.Series) -> list[Cell]:
    """The cells naming an import: its env (only when several envs imported) and name."""
    several = imports["env"].nunique() > 1
    return ([text_cell(r["env"])] if several else []) + [text_cell(r["name"])]


def imports_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """Imported sub-policies: re-evaluated return against the expected return ± tolerance; None without imports."""
    imports = stats["imports"]
    if imports.empty:
        return None
    rows, css = [], []
    for _, r in imports.iterrows():
        within = _within(r["within_tolerance"])
        if within is None:
            check = Cell("not checked (no expected return)")
        elif within:
            check = Cell("within tolerance", {"within": 1.0}, "verdict ok")
        else:
            check = Cell("OUTSIDE tolerance", {"within": 0.0}, "verdict bad")  # the numbers: the row, and the box above
        expected = (Cell("–") if is_missing(r["expected_return"]) else
                    Cell(f"{fmt(r['expected_return'])} ± {fmt(r['tolerance'])}",
                         {"value": as_float(r["expected_return"]), "tolerance": as_float(r["tolerance"])}))
        rows.append([*_import_keys(imports, r), text_cell(r["algo"]),
                     Cell(f"{fmt(r['measured_mean'])} ± {fmt(r['measured_std'])}",
                          {"value": as_float(r["measured_mean"]), "std": as_float(r["measured_std"])}),
                     int_cell(r["episodes"]), expected, check])
        css.append("warn" if within is False else "")
    keys = ["env", "name"] if imports["env"].nunique() > 1 else ["name"]
    return Table(id="imports", title="Imported sub-policies: re-evaluation against the expected return",
                 caption=("Sub-policies trained elsewhere, converted and re-evaluated here: measured return = mean ± std "
                          "(ddof 0) over the deterministic re-evaluation episodes; expected = the configured return ± "
                          "its absolute tolerance. OUTSIDE tolerance (row in bold) marks an import whose measured mean "
                          "differs from the expected return by more than the tolerance."),
                 columns=[*keys, "algo", "measured return", "episodes", "expected", "check"], rows=rows,
                 align="l" * len(keys) + "lrrrl", row_css=css)


def imports_sources_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """Where each imported sub-policy came from: SB3 version, model-zip sha256 and source; None without imports."""
    imports = stats["imports"]
    if imports.empty:
        return None
    rows = [[*_import_keys(imports, r), text_cell(r["sb3_version"] or "unknown"),
             text_cell(str(r["source_sha256"])[:16]), text_cell(r["source"])] for _, r in imports.iterrows()]
    keys = ["env", "name"] if imports["env"].nunique() > 1 else ["name"]
    return Table(id="imports_sources", title="Imported sub-policies: sources",
                 caption=("SB3: the stable-baselines3 version that saved the source; sha256: the first 16 hex digits "
                          "of the model zip's (all 64 in results/stats/imports.csv); source: the zip or rl-zoo folder."),
                 columns=[*keys, "SB3", "sha256", "source"], rows=rows, align="l" * (len(keys) + 3))


def failed_warnings(stats: StatsBundle) -> list[str]:
    """One sentence per run that diverged (failed.csv): it is missing from every statistic of this report."""
    return [f"{r['message']}. This run is left out of every statistic below; delete its failed.json to retry it."
            for _, r in stats["failed"].iterrows()]


def failed_runs_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """The runs that diverged (failed.csv): what became NaN or infinite, and at which training step; None if none."""
    failed = stats["failed"]
    if failed.empty:
        return None
    rows = [[text_cell(r["kind"]), text_cell(r["run"]), text_cell(r["quantity"]), int_cell(r["step"]),
             text_cell(r["value"])] for _, r in failed.iterrows()]
    return Table(id="failed_runs", title="Runs that diverged",
                 caption=("Runs whose rewards, actions, observations, losses, parameters or returns became NaN or "
                          "infinite: the job stopped at that training step and recorded it in failed.json."),
                 columns=["kind", "run", "what diverged", "training step", "value"], rows=rows, align="llp{0.3\\linewidth}rl",
                 row_css=["warn"] * len(rows))


def picker_cost_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """Provenance: where the picker jobs' time went, per term (picker_cost.csv); None when no job recorded it."""
    cost = stats["picker_cost"]
    if cost.empty:
        return None
    rows = [[text_cell(r["env"]), int_cell(r["term"]), int_cell(r["n_runs"]), num_cell(r["train_seconds"], 0),
             num_cell(r["curve_eval_seconds"], 0), num_cell(r["final_eval_seconds"], 0), pct_cell(r["curve_eval_share"])]
            for _, r in cost.iterrows()]
    return Table(id="picker_cost", title="Picker jobs: time by phase",
                 caption=(f"Wall seconds of the picker jobs (budget {meta.get('budget', '?')}), summed over runs, from "
                          "each job's summary.json: training (with its TD updates), the greedy curve evaluations "
                          "and the final evaluation. Curve share: the curve evaluations' part of the three, the "
                          "price of the learning curves (bench/bench_picker.py prints it for every budget)."),
                 columns=["env", "k", "runs", "training s", "curve evaluation s", "final evaluation s",
                          "curve share"], rows=rows)
