"""The stats command end to end on a results tree in the documented layout."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from picker.stats import cli
from picker import layout
from picker.stats.run import TABLES

from stats_fixtures import ENV, make_results

REQUIRED = {  # the columns the report stage reads (never rename or drop)
    "runs": "env,kind,label,scenario,variant,term,algo,arch,member,seed,final_mean,final_std,final_episodes,"
            "last_curve_mean,last_curve_std",
    "curves": "env,kind,label,scenario,variant,term,algo,arch,step,n_seeds,mean,ci_low,ci_high,mean_ma,ci_low_ma,ci_high_ma",
    "claims": "claim_id,claim,scenario,measurement,ci_low,ci_high,verdict,detail",
    "figure6": "env,scenario,variant,term,final_reward,std,threshold_min,threshold_avg,threshold_max,conf_min,conf_avg,"
               "conf_max,mean,t_ci_low,t_ci_high,p_mean_gt_min,p_mean_gt_avg,p_mean_gt_max,seed_boot_low,"
               "seed_boot_high,n_episodes,n_seeds",
    "episodes": "source,env,kind,scenario,variant,term,member,algo,arch,seed,phase,step,eval_index,episode,return,length",
}


def _run(root: Path, files: list[Path], out: str = "stats") -> int:
    return cli.main(["--config", str(root / "results/config.json"), "--results", str(root / "results"),
                     "--out", str(root / out), *map(str, files)])


def test_tables_from_results_tree(results_tree: tuple[Path, list[Path]]) -> None:
    root, files = results_tree
    assert _run(root, files) == 0
    out = root / "stats"
    for name, cols in REQUIRED.items():
        header = pd.read_csv(out / f"{name}.csv", nrows=0).columns.tolist()
        assert header[: len(cols.split(","))] == cols.split(","), name
    runs = pd.read_csv(out / "runs.csv")
    assert set(runs.kind) == {"subpolicy", "picker", "member", "random_picker", "random_actions"}
    k1 = runs[(runs.label == "similar/paper/k1") & (runs.seed == 0)].iloc[0]
    assert k1.final_mean == pytest.approx(-181.0)  # base -180 - term 1, episodes symmetric around it
    assert k1.final_std == pytest.approx(pd.Series([-183, -181, -179, -177, -185]).std(ddof=0))
    curves = pd.read_csv(out / "curves.csv")
    c = curves[curves.label == "similar/paper/k1"].sort_values("step")
    assert c["mean"].tolist() == pytest.approx([-196.0, -176.0])  # base -181 (seed 0), -171 (seed 1); points base-20, base
    assert c["mean_ma"].tolist() == pytest.approx([-196.0, -186.0])
    summary = pd.read_csv(out / "selection_summary.csv")
    train = summary[(summary.term == 6) & (summary.phase == "train") & (summary.member == "ppo")].iloc[0]
    assert train.share_mean == pytest.approx(0.95) and train.env_steps_mean == pytest.approx(1900)
    fig6 = pd.read_csv(out / "figure6.csv")
    assert fig6.threshold_avg.tolist() == pytest.approx([-300.0, -300.0])
    claims = pd.read_csv(out / "claims.csv")
    assert set(claims.verdict) <= {"supported", "not supported", "inconclusive"}
    c2 = claims[(claims.claim_id == "C2") & (claims.role == "claim")].iloc[0]
    # a largest share of 0.4 in both seeds is below 1/3 + 0.2, but 2 runs give the betting interval [0, 1]
    assert c2.measurement == pytest.approx(0.4) and c2.method == "betting CI"
    assert (c2.ci_low, c2.ci_high) == (0.0, 1.0) and c2.verdict == "inconclusive"
    tests = pd.read_csv(out / "tests.csv")
    assert set(tests.test) == {"welch_t", "mann_whitney_u"} and (tests.p_holm >= tests.p_value).all()
    # picker job timings from the summaries beside final.json: k1 both seeds (30 s training each), k6 seed 0 only
    cost = pd.read_csv(out / "picker_cost.csv").set_index("term")
    assert cost.loc[1, ["n_runs", "train_seconds", "curve_eval_seconds", "final_eval_seconds"]].tolist() == [2, 60, 20, 10]
    assert cost.loc[1, "curve_eval_share"] == pytest.approx(20 / 90)
    assert cost.loc[6, "n_runs"] == 1 and cost.loc[6, "curve_eval_share"] == pytest.approx(10 / 20)
    stats = json.loads((out / "stats.json").read_text())
    assert stats["metadata"]["bootstrap_reps"] == 50 and stats["metadata"]["seeds"] == [0, 1]
    # one env: every table but the across-task ones, which a single-env run does not write (its outputs unchanged),
    # and the across-set ones, which only a config with scenarios.per_seed writes
    single = layout.stats_tables(1)
    assert set(stats["tables"]) == set(single) and set(TABLES) - set(single) == {
        "claims_across_tasks", "aggregates_across_tasks", "improvement_across_tasks", "profiles_across_tasks",
        "claims_across_sets", "aggregates_across_sets", "improvement_across_sets", "profiles_across_sets",
        "variance_split", "claims_across_tasks_sets"}
    assert not any((out / f"{name}.csv").exists() for name in set(TABLES) - set(single))
    assert len(stats["tables"]["runs"]) == len(runs)


def test_same_inputs_same_numbers(results_tree: tuple[Path, list[Path]]) -> None:
    root, files = results_tree
    assert _run(root, files, "a") == 0 and _run(root, files, "b") == 0
    for name in layout.stats_tables(1):
        assert (root / "a" / f"{name}.csv").read_text() == (root / "b" / f"{name}.csv").read_text(), name


def test_bootstrap_workers_change_no_byte(results_tree: tuple[Path, list[Path]]) -> None:
    """The rliable tables' parts run on forked processes with --threads > 1: the same rows in the same order."""
    root, files = results_tree
    assert _run(root, files, "one") == 0
    assert cli.main(["--config", str(root / "results/config.json"), "--results", str(root / "results"),
                     "--out", str(root / "three"), "--threads", "3", *map(str, files)]) == 0
    for name in ("aggregates", "improvement", "profiles", "efficiency"):
        one = (root / "one" / f"{name}.csv").read_text()
        assert one.count("\n") > 1, f"{name}.csv has no rows: the comparison would prove nothing"
        assert (root / "three" / f"{name}.csv").read_text() == one, name
    assert (root / "three" / "stats.json").read_bytes() == (root / "one" / "stats.json").read_bytes()


def test_threads_below_one_is_refused(results_tree: tuple[Path, list[Path]], capsys) -> None:
    root, files = results_tree
    assert cli.main(["--config", str(root / "results/config.json"), "--out", str(root / "zero"), "--threads", "0",
                     *map(str, files)]) == 1
    assert "--threads 0" in capsys.readouterr().err and not (root / "zero").exists()


def test_missing_and_malformed_inputs_name_the_file(results_tree: tuple[Path, list[Path]], capsys) -> None:
    root, files = results_tree
    picker_final = next(f for f in files if "pickers" in str(f))
    picker_final.unlink()
    assert _run(root, files) == 1
    err = capsys.readouterr().err
    assert str(picker_final) in err and "missing file" in err
    assert not (root / "stats" / "runs.csv").exists()  # nothing written before the inputs are good
    make_results(root)
    sel = picker_final.parent / "selections.csv"
    sel.write_text("phase,step,member,decisions\ntrain,1,ppo,1\n")
    assert _run(root, files) == 1
    assert "selections.csv: missing column(s) ['env_steps']" in capsys.readouterr().err


def test_discovery_without_file_list(results_tree: tuple[Path, list[Path]]) -> None:
    root, files = results_tree
    assert _run(root, []) == 0
    assert len(pd.read_csv(root / "stats" / "runs.csv")) == sum(1 for f in files if "scenarios" not in str(f))


def test_external_results_alone(tmp_path: Path) -> None:
    """The original Picker code's CSVs re-analysed with no pipeline output at all."""
    (tmp_path / "k6.csv").write_text("index,mean,std\n2,900,100\n4,1026.0,151.9\n")
    (tmp_path / "k6_sel.csv").write_text("ppo,trpo,sac\n480000,15000,4257\n")
    (tmp_path / "k1.csv").write_text("index,mean,std\n2,950,90\n4,962.8,82.1\n")
    common = {"env": "AntBulletEnv-v0", "kind": "picker", "scenario": "similar", "variant": "original",
              "source": "picker-original"}
    config = {"envs": ["AntBulletEnv-v0"], "budget": "paper", "seeds": [0],
              "stats": {"bootstrap_reps": 50, "seed": 1},
              "external_results": {"only": True, "scenarios": [
                  {"env": "AntBulletEnv-v0", "name": "similar", "rule": "similar",
                   "members": {"ppo": 996, "trpo": 963, "sac": 983}}], "runs": [
                  {**common, "format": "picker_curve", "path": "k6.csv", "term": 6},
                  {**common, "format": "picker_selections", "path": "k6_sel.csv", "term": 6},
                  {**common, "format": "picker_curve", "path": "k1.csv", "term": 1}]}}
    (tmp_path / "config.json").write_text(json.dumps(config))
    code = cli.main(["--config", str(tmp_path / "config.json"), "--out", str(tmp_path / "stats"),
                     "--base", str(tmp_path), "--results", str(tmp_path / "nothing")])
    assert code == 0
    fig6 = pd.read_csv(tmp_path / "stats" / "figure6.csv").set_index("term")
    assert round(100 * fig6.loc[6, "conf_min"]) == 66 and round(100 * fig6.loc[1, "conf_avg"]) == 41
    sel = pd.read_csv(tmp_path / "stats" / "selection_summary.csv")
    assert sel[sel.member == "ppo"].share_mean.iloc[0] == pytest.approx(480000 / 499257)
    assert len(pd.read_csv(tmp_path / "stats" / "runs.csv")) == 2
    paper_rows = pd.read_csv(tmp_path / "stats" / "paper.csv")
    assert len(paper_rows[(paper_rows.figure == 6) & paper_rows.quantity.str.startswith("conf")]) == 18


def test_one_seed_gives_tables_with_honest_gaps(tmp_path: Path) -> None:
    files = make_results(tmp_path, seeds=(0,), terms=(1, 3, 12))
    assert _run(tmp_path, files) == 0
    curves = pd.read_csv(tmp_path / "stats" / "curves.csv")
    assert curves.ci_low.isna().all() and (curves.n_seeds == 1).all()  # no spread estimate from one seed
    claims = pd.read_csv(tmp_path / "stats" / "claims.csv")
    assert set(claims.claim_id) == {"C1", "C2", "C4", "C5"}
    returns = claims[claims.claim_id.isin(["C1", "C4", "C5"])]
    across, within = returns[returns.level == "across runs"], returns[returns.level == "within run"]
    # C1, C4 on one seed each: no verdict (1 of 1 seed beyond is no evidence that most are), no interval of the mean
    assert (across[across.claim_id != "C5"].verdict == "inconclusive").all()
    typical_rows = returns.quantity.str.endswith("typical run")
    assert across[(across.claim_id != "C5") & ~typical_rows].ci_low.isna().all()
    # within the run: the mean of the final episodes is an estimate only (no valid interval for unbounded returns);
    # the typical episode's row, the fraction of episodes beyond the bound, gets the exact sign test's interval
    means, typical = within[~typical_rows], within[typical_rows]
    assert means.ci_low.isna().all() and (means.verdict == "inconclusive").all() and means["mean"].notna().all()
    assert typical.ci_low.notna().all() and typical.ci_high.notna().all() and typical.measurement.notna().all()
    assert (typical.method == "sign test (exact)").all()
    assert (claims[claims.headline].level == "within run").all()  # one seed: the headline rests on episodes
    agg = pd.read_csv(tmp_path / "stats" / "aggregates.csv")
    assert (agg.ci_low == agg.estimate).all() and (agg.n_runs == 1).all()


@pytest.mark.parametrize("role,judged", [(None, {"C2"}), ("differ", {"C2", "C3"}), ("similar", {"C2", "C4"})])
def test_a_fixed_scenario_is_judged_as_the_paper_scenario_its_role_names(tmp_path: Path, role, judged) -> None:
    # the paper's own sub-policies come as a fixed scenario: without a role no claim knows which scenario it is
    files = make_results(tmp_path, scenario="paper_members")
    scenario_json = tmp_path / "results" / ENV / "scenarios" / "paper_members.json"
    record = json.loads(scenario_json.read_text())
    scenario_json.write_text(json.dumps(dict(record, rule="fixed")))
    config_json = tmp_path / "results" / "config.json"
    resolved = json.loads(config_json.read_text())
    resolved["config"]["scenarios"] = {"paper_members": {"rule": "fixed", "members": ["ppo", "trpo", "sac"],
                                                         **({"role": role} if role else {})}}
    config_json.write_text(json.dumps(resolved))
    assert _run(tmp_path, files) == 0
    claims = pd.read_csv(tmp_path / "stats" / "claims.csv")
    assert {"C2", "C3", "C4"} & set(claims.claim_id) == judged


def test_a_two_env_config_writes_the_across_task_tables(tmp_path: Path, monkeypatch) -> None:
    # the fixture's results written again under a second env (its spec exists, so reference scores load): the
    # claims run on 2 envs, so the stats write the across-task tables too, with rows, and stats.json holds them
    import stats_fixtures

    files = make_results(tmp_path, seeds=(0, 1, 2))
    monkeypatch.setattr(stats_fixtures, "ENV", "HopperBulletEnv-v0")
    files += make_results(tmp_path, seeds=(0, 1, 2))
    path = tmp_path / "results/config.json"
    record = json.loads(path.read_text())
    record["config"]["envs"] = [ENV, "HopperBulletEnv-v0"]
    path.write_text(json.dumps(record))
    assert _run(tmp_path, files) == 0
    out = tmp_path / "stats"
    stats = json.loads((out / "stats.json").read_text())
    assert set(stats["tables"]) == set(layout.stats_tables(2)) == set(TABLES) - {
        "claims_across_sets", "aggregates_across_sets", "improvement_across_sets", "profiles_across_sets",
        "variance_split", "claims_across_tasks_sets"}
    across = pd.read_csv(out / "claims_across_tasks.csv")
    assert set(across.claim_id) == {"C1", "C2", "C4"} and set(across.n_tasks) == {2} and set(across.absent) == {0}
    aggregates = pd.read_csv(out / "aggregates_across_tasks.csv")
    assert set(aggregates.tasks) == {f"{ENV} HopperBulletEnv-v0"} and set(aggregates.n_runs) == {3}
    assert aggregates.status.str.startswith("descriptive").all()
    for name in ("improvement_across_tasks", "profiles_across_tasks"):
        assert len(pd.read_csv(out / f"{name}.csv")) > 0, name


@pytest.mark.parametrize("split_distance", [0.25, None])
def test_a_scenario_its_rule_cannot_split_decides_no_claim(tmp_path: Path, monkeypatch, split_distance) -> None:
    # two envs with the fixture's "similar" scenario; on the second its record's target and members say the members
    # are not similar (-200 .. -400 around -400: 0.5 x |-400|): its runs are in the tables, no claim rests on it,
    # and the across-task claims name it as not built there
    import stats_fixtures

    files = make_results(tmp_path, seeds=(0, 1, 2))
    monkeypatch.setattr(stats_fixtures, "ENV", "HopperBulletEnv-v0")
    files += make_results(tmp_path, seeds=(0, 1, 2))
    scenario_json = tmp_path / "results/HopperBulletEnv-v0/scenarios/similar.json"
    record = json.loads(scenario_json.read_text())
    scenario_json.write_text(json.dumps(dict(record, target=-400.0)))
    path = tmp_path / "results/config.json"
    resolved = json.loads(path.read_text())
    resolved["config"]["envs"] = [ENV, "HopperBulletEnv-v0"]
    resolved["config"].setdefault("stats", {}).setdefault("claims", {})["split_distance"] = split_distance
    path.write_text(json.dumps(resolved))
    assert _run(tmp_path, files) == 0
    out = tmp_path / "stats"
    checks = pd.read_csv(out / "scenario_checks.csv").set_index("env")
    if split_distance is None:  # nothing checked: both built, and the claims run on both
        assert checks.built.all() and checks.reason.str.contains("not checked").all()
        assert set(pd.read_csv(out / "claims.csv").env) == {ENV, "HopperBulletEnv-v0"}
        return
    assert bool(checks.loc[ENV, "built"]) and not bool(checks.loc["HopperBulletEnv-v0", "built"])
    assert checks.loc["HopperBulletEnv-v0", "distance"] == pytest.approx(0.5)
    assert "members not similar: ppo returns -200.0" in checks.loc["HopperBulletEnv-v0", "reason"]
    claims = pd.read_csv(out / "claims.csv")
    assert set(claims.env) == {ENV}
    runs = pd.read_csv(out / "runs.csv")
    assert "HopperBulletEnv-v0" in set(runs.env)  # its pickers still ran and are shown
    across = pd.read_csv(out / "claims_across_tasks.csv")
    assert set(across.n_tasks) == {1} and set(across.absent) == {1}
    assert across.headline.str.contains("not built on 1").all()
    assert across.tasks.str.contains("HopperBulletEnv-v0: not built").all()
    assert not across.headline.str.contains("absent on").any()
    aggregates = pd.read_csv(out / "aggregates_across_tasks.csv")
    assert aggregates.empty  # one built task left: nothing to aggregate across


def test_a_scenario_at_the_level_of_random_actions_decides_no_claim(tmp_path: Path, monkeypatch) -> None:
    # two envs with the fixture's "similar" scenario (members -200, -300, -400 around -300: 0.33 x |-300|, similar at
    # split_distance 0.5). On the second, random actions return -350 (their runs rewritten): the floor is 0.25 of
    # the way from -350 to the best checkpoint's -199.33 (ppo seed 2's last evaluation: -198, -201, -199), -312.33,
    # and sac's -400 is below it
    import stats_fixtures

    files = make_results(tmp_path, seeds=(0, 1, 2))
    monkeypatch.setattr(stats_fixtures, "ENV", "HopperBulletEnv-v0")
    files += make_results(tmp_path, seeds=(0, 1, 2))
    for env in (ENV, "HopperBulletEnv-v0"):
        scenario_json = tmp_path / f"results/{env}/scenarios/similar.json"
        scenario_json.write_text(json.dumps(dict(json.loads(scenario_json.read_text()), target=-300.0)))
    for seed in (0, 1, 2):
        final = tmp_path / f"results/HopperBulletEnv-v0/baselines/random-actions/seed{seed}/final.json"
        record = json.loads(final.read_text())
        final.write_text(json.dumps(dict(record, returns=[-350.0] * 5, mean=-350.0, std=0.0)))
    path = tmp_path / "results/config.json"
    resolved = json.loads(path.read_text())
    resolved["config"]["envs"] = [ENV, "HopperBulletEnv-v0"]
    resolved["config"].setdefault("stats", {}).setdefault("claims", {})["split_distance"] = 0.5
    path.write_text(json.dumps(resolved))
    assert _run(tmp_path, files) == 0
    out = tmp_path / "stats"
    checks = pd.read_csv(out / "scenario_checks.csv").set_index("env")
    assert bool(checks.loc[ENV, "built"]) and checks.loc[ENV, "floor_return"] < -400.0
    hopper = checks.loc["HopperBulletEnv-v0"]
    assert not bool(hopper["built"]) and hopper["random_return"] == pytest.approx(-350.0)
    assert hopper["best_return"] == pytest.approx(-200.0 + 2 / 3) and hopper["floor"] == pytest.approx(0.25)
    assert hopper["floor_return"] == pytest.approx(-350.0 + 0.25 * (150.0 + 2 / 3))
    assert hopper["reason"].startswith("member below the floor: sac returns -400.0, below -312.3")
    # what its checkpoints say would build it: each member's algorithm's first checkpoint at or above the floor, the
    # best run's at that step (ppo's step-1000 evaluations -250, trpo's -350 then -300 + seed / 3: seed 2's), or
    # none by its last (sac's best -399.3)
    assert hopper["reach"] == ("checkpoints at or above the floor -312.3: ppo first at 1,000 steps (-250.0, mlp seed "
                               "0); trpo first at 2,000 steps (-299.3, mlp seed 2); sac not by its last checkpoint at "
                               "2,000 steps (best -399.3 at 2,000): a longer budget, by how much no curve here says")
    assert pd.isna(checks.loc[ENV, "reach"])  # built: nothing to say
    assert set(pd.read_csv(out / "claims.csv").env) == {ENV}
    across = pd.read_csv(out / "claims_across_tasks.csv")
    assert across.tasks.str.contains("HopperBulletEnv-v0: not built").all()
