"""Scenario rules on hand-set checkpoint returns (see conftest.pendulum_summaries for the table)."""

from __future__ import annotations

import json

import pytest

from picker_helpers import write_summary
from picker.scenarios import build as sc
from picker.scenarios.cli import main as sc_main


def _pick(members):
    return {m["name"]: (m["seed"], m["step"], m["mean"]) for m in members}


def test_similar_picks_closest_to_lowest_best(pendulum_summaries):
    target, members = sc.build_similar(sc.candidates(pendulum_summaries), ["ppo", "trpo", "sac"])
    assert target == -500.0  # bests: ppo -100, trpo -300, sac -500
    assert _pick(members) == {"ppo": (0, 2000, -400.0), "trpo": (0, 2000, -600.0), "sac": (0, 2000, -500.0)}
    assert members[0]["returns"] == [-401.0, -399.0]  # from evaluations.npz, row of step 2000


def test_differ_best_of_lead_and_fractions_of_it(pendulum_summaries):
    lead, members = sc.build_differ(sc.candidates(pendulum_summaries), ["ppo", "trpo", "sac"], [3.0, 9.0])
    assert lead == -100.0
    # trpo (second best) near 3 * -100 = -300, sac near 9 * -100 = -900
    assert _pick(members) == {"ppo": (1, 3000, -100.0), "trpo": (0, 3000, -300.0), "sac": (1, 2000, -900.0)}


def test_differ_needs_one_fraction_per_other_algo(pendulum_summaries):
    with pytest.raises(sc.ScenarioError, match=r"fractions \[0.5\] must have one entry per non-leading algo"):
        sc.build_differ(sc.candidates(pendulum_summaries), ["ppo", "trpo", "sac"], [0.5])


def test_missing_algo_is_named(pendulum_summaries):
    ppo_only = [p for p in pendulum_summaries if "ppo-" in str(p)]
    with pytest.raises(sc.ScenarioError, match=r"no checkpoints for algo\(s\) \['trpo'\]"):
        sc.build_similar(sc.candidates(ppo_only), ["ppo", "trpo"])


def test_missing_summary_file(tmp_path):
    with pytest.raises(sc.ScenarioError, match="does not exist"):
        sc.candidates([tmp_path / "nope" / "summary.json"])


def test_fixed_scenario_names_missing_member(tmp_path, pendulum_zips):
    path = write_summary(tmp_path / "external" / "zoo-ppo", "ppo", "mlp", 0, [(0, pendulum_zips["ppo"], 12.0)])
    members = sc.build_fixed([path], ["zoo-ppo"])
    assert members[0]["name"] == "zoo-ppo" and members[0]["source"] == "external"
    with pytest.raises(sc.ScenarioError, match="'zoo-sac', which has no external summary; available: \\['zoo-ppo'\\]"):
        sc.build_fixed([path], ["zoo-ppo", "zoo-sac"])


def test_cli_writes_scenario(tmp_path, pendulum_summaries):
    out = tmp_path / "similar.json"
    code = sc_main(["--name", "similar", "--rule", "similar", "--algos", "ppo", "trpo", "sac",
                    "--summaries", *map(str, pendulum_summaries), "--out", str(out)])
    assert code == 0
    record = json.loads(out.read_text())
    assert record["name"] == "similar" and [m["name"] for m in record["members"]] == ["ppo", "trpo", "sac"]
    for key in ("source", "algo", "arch", "seed", "step", "checkpoint", "normalization", "time_feature", "returns",
                "mean", "std"):
        assert key in record["members"][0]


# ---- fixed scenarios mixing trained runs and external sub-policies ----
# pendulum_summaries: ppo-mlp/seed0 checkpoints (1000, -900), (2000, -400), (3000, -150);
# sac-mlp/seed1: (1000, -1300), (2000, -900), (3000, -520); returns of a checkpoint are mean -+ 1.


def test_parse_member_references():
    ref = sc.parse_member("ppo-mlp/seed0")
    assert (ref.source, ref.algo, ref.arch, ref.seed, ref.select, ref.name) == ("trained", "ppo", "mlp", 0, "best",
                                                                               "ppo-mlp-seed0")
    assert sc.parse_member("sac-leaky/seed12@final").select == "final"
    assert sc.parse_member("sac-leaky/seed12@2000").select == 2000
    assert sc.parse_member("ppo-mlp/seed0@best").key == ref.key
    assert sc.parse_member("ppo-mlp/seed0@final").name == "ppo-mlp-seed0@final"
    ext = sc.parse_member("zoo-ppo")
    assert (ext.source, ext.name, ext.algo) == ("external", "zoo-ppo", None)
    other = sc.parse_member("AntFrontLame-v0:ppo-mlp/seed0@final")
    assert (other.env, other.run, other.select, other.name) == ("AntFrontLame-v0", "ppo-mlp/seed0", "final",
                                                                "AntFrontLame-v0-ppo-mlp-seed0@final")
    assert other.key != sc.parse_member("ppo-mlp/seed0@final").key  # another env's run is another checkpoint


def test_a_member_from_another_env_comes_from_that_envs_run(tmp_path, pendulum_zips):
    paths = {env: write_summary(tmp_path / "results" / env / "subpolicies" / "ppo-mlp" / "seed0", "ppo", "mlp", 0,
                                [(1000, pendulum_zips["ppo"], mean)])
             for env, mean in (("Home-v0", 10.0), ("Other-v0", 20.0))}
    members = sc.build_fixed(list(paths.values()), ["ppo-mlp/seed0", "Other-v0:ppo-mlp/seed0"], env="Home-v0")
    assert [(m["name"], m["source_env"], m["mean"]) for m in members] == [
        ("ppo-mlp-seed0", "Home-v0", 10.0), ("Other-v0-ppo-mlp-seed0", "Other-v0", 20.0)]
    with pytest.raises(sc.ScenarioError, match=r"'Third-v0:ppo-mlp/seed0', which has no trained sub-policy summary on "
                                               r"Third-v0; available: \['Home-v0:ppo-mlp/seed0', 'Other-v0:ppo-mlp/seed0'\]"):
        sc.build_fixed(list(paths.values()), ["Third-v0:ppo-mlp/seed0"], env="Home-v0")


@pytest.mark.parametrize("given, match", [
    ("ppo-mlp/seed0@last", r"'ppo-mlp/seed0@last' has selector '@last'; accepted: '@best' \(default\), '@final' or '@<step>'"),
    ("ppo-mlp/0", r"'ppo-mlp/0' is not a member reference; accepted: an external sub-policy name, or '\[\{env\}:\]\{algo\}-\{arch\}/seed\{seed\}'"),
    ("Ant:Lame:ppo-mlp/seed0", r"'Ant:Lame:ppo-mlp/seed0' is not a member reference"),
    ("ppo/seed0", r"'ppo/seed0' is not a member reference"),
    ("zoo@final", r"'zoo@final' is not a member reference"),
])
def test_bad_member_reference_is_named(given, match):
    with pytest.raises(sc.ScenarioError, match=match):
        sc.parse_member(given, where="config scenarios.mix.members[0]")


@pytest.fixture
def mixed_inputs(tmp_path, pendulum_summaries, pendulum_zips) -> list:
    """ppo-mlp and sac-mlp, seeds 0 and 1 (trained), plus the external zoo-trpo (one checkpoint, mean 12)."""
    external = write_summary(tmp_path / "external" / "zoo-trpo", "trpo", "external", None,
                             [(0, pendulum_zips["trpo"], 12.0)])
    trained = [p for p in pendulum_summaries if p.parent.parent.name in ("ppo-mlp", "sac-mlp")]
    return trained + [external]


def test_fixed_mixes_trained_and_external_members(tmp_path, mixed_inputs):
    out = tmp_path / "mix.json"
    code = sc_main(["--name", "mix", "--rule", "fixed",
                    "--members", "ppo-mlp/seed0", "zoo-trpo", "sac-mlp/seed1@final", "ppo-mlp/seed0@2000",
                    "--summaries", *map(str, mixed_inputs), "--out", str(out)])
    assert code == 0
    record = json.loads(out.read_text())
    assert record["rule"] == "fixed" and record["target"] is None
    got = [(m["name"], m["ref"], m["source"], m["algo"], m["seed"], m["step"], m["select"], m["mean"], m["returns"])
           for m in record["members"]]
    assert got == [
        ("ppo-mlp-seed0", "ppo-mlp/seed0", "trained", "ppo", 0, 3000, "best", -150.0, [-151.0, -149.0]),
        ("zoo-trpo", "zoo-trpo", "external", "trpo", None, 0, None, 12.0, [11.0, 13.0]),
        ("sac-mlp-seed1@final", "sac-mlp/seed1@final", "trained", "sac", 1, 3000, "final", -520.0, [-521.0, -519.0]),
        ("ppo-mlp-seed0@2000", "ppo-mlp/seed0@2000", "trained", "ppo", 0, 2000, 2000, -400.0, [-401.0, -399.0]),
    ]
    ppo = record["members"][0]
    assert ppo["checkpoint"] == ppo_zip(mixed_inputs) and ppo["summary"].endswith("ppo-mlp/seed0/summary.json")
    assert all(m["target"] is None for m in record["members"])


def ppo_zip(paths) -> str:
    return json.loads(next(p for p in paths if p.parent.parent.name == "ppo-mlp").read_text())["checkpoints"][0]["path"]


def test_best_is_the_earliest_of_tied_checkpoints(tmp_path, pendulum_zips):
    path = write_summary(tmp_path / "subpolicies" / "ppo-mlp" / "seed0", "ppo", "mlp", 0,
                         [(1000, pendulum_zips["ppo"], -5.0), (2000, pendulum_zips["ppo"], -1.0),
                          (3000, pendulum_zips["ppo"], -1.0)])
    assert [m["step"] for m in sc.build_fixed([path], ["ppo-mlp/seed0", "ppo-mlp/seed0@final"])] == [2000, 3000]


def test_missing_step_lists_the_available_steps(mixed_inputs):
    with pytest.raises(sc.ScenarioError, match=r"'ppo-mlp/seed0@2500': .* has no checkpoint at step 2500; "
                                               r"available steps: \[1000, 2000, 3000\]"):
        sc.build_fixed(mixed_inputs, ["ppo-mlp/seed0@2500"])


def test_missing_trained_summary_lists_the_available_ones(mixed_inputs):
    with pytest.raises(sc.ScenarioError, match=r"'trpo-mlp/seed0', which has no trained sub-policy summary; "
                                               r"available: \['ppo-mlp/seed0', 'ppo-mlp/seed1', 'sac-mlp/seed0', "
                                               r"'sac-mlp/seed1', 'zoo-trpo'\]"):
        sc.build_fixed(mixed_inputs, ["zoo-trpo", "trpo-mlp/seed0"])


def test_summary_contradicting_its_folder_is_refused(tmp_path, pendulum_zips):
    path = write_summary(tmp_path / "subpolicies" / "ppo-mlp" / "seed0", "ppo", "mlp", 3,
                         [(1000, pendulum_zips["ppo"], -5.0)])
    with pytest.raises(sc.ScenarioError, match=r"holds algo/arch/seed \('ppo', 'mlp', 3\), but its folder says 'ppo-mlp/seed0'"):
        sc.build_fixed([path], ["ppo-mlp/seed0"])


def test_same_checkpoint_twice_is_warned(mixed_inputs, capsys):
    members = sc.build_fixed(mixed_inputs, ["ppo-mlp/seed0", "ppo-mlp/seed0@3000"])
    assert [m["step"] for m in members] == [3000, 3000]
    assert "'ppo-mlp-seed0' and 'ppo-mlp-seed0@3000' are the same checkpoint" in capsys.readouterr().err


def test_mixed_scenario_loads_for_the_picker(tmp_path, mixed_inputs):
    from picker.pickers.train import load_members
    from picker.envspec import load_spec

    out = tmp_path / "mix.json"
    assert sc_main(["--name", "mix", "--rule", "fixed", "--members", "zoo-trpo", "ppo-mlp/seed1@1000",
                    "--summaries", *map(str, mixed_inputs), "--out", str(out)]) == 0
    _, members = load_members(out, load_spec("Pendulum-v1"))
    assert [m.name for m in members] == ["zoo-trpo", "ppo-mlp-seed1@1000"]


def _members(rule, target, means):
    """Scenario members as the rules write them: the lead of differ carries the scenario's target as its own."""
    out = []
    for i, mean in enumerate(means):
        own = target if (rule == "similar" or i == 0) else 0.5 * target
        out.append({"name": f"m{i}", "mean": mean, "target": own})
    return out


@pytest.mark.parametrize("rule, target, means, built, distance", [
    ("similar", 996.0, [996.0, 963.0, 983.0], True, 33 / 996),        # the paper's Fig. 5/6 members
    ("similar", 1000.0, [1000.0, 740.0, 1010.0], False, 0.26),        # one member a quarter below
    ("similar", 1000.0, [1000.0, 750.0, 1240.0], True, 0.25),         # the threshold itself is similar
    ("similar", -500.0, [-500.0, -400.0, -600.0], True, 0.2),         # negative returns: units of |target|
    ("similar", -500.0, [-500.0, -300.0, -600.0], False, 0.4),
    ("differ", 2024.0, [2024.0, 1000.0, 557.0], True, 1024 / 2024),   # the paper's Fig. 4 members
    ("differ", 1000.0, [1000.0, 800.0, 300.0], False, 0.2),           # the second member is near the lead
    ("differ", -884.8, [-884.8, -884.8, -1089.2], False, 0.0),        # Pendulum smoke: two members alike
    ("differ", -100.0, [-100.0, -300.0, -900.0], True, 2.0),          # fractions above 1 of a negative lead
])
def test_split_check(rule, target, means, built, distance):
    split = sc.split_check(rule, target, _members(rule, target, means))
    assert split["built"] is built and split["distance"] == pytest.approx(distance)
    assert split["threshold"] == sc.SPLIT_DISTANCE
    assert (split["reason"] == "") is built
    if not built:
        assert ("not similar" if rule == "similar" else "not different") in split["reason"]


def test_split_check_of_zero_target_and_unchecked_records():
    zero = sc.split_check("similar", 0.0, _members("similar", 0.0, [0.0, 1.0]))
    assert not zero["built"] and "target return is 0.0" in zero["reason"]
    assert sc.split_check("fixed", None, [{"name": "a", "mean": 1.0}])["built"]
    assert sc.split_check("differ", None, _members("differ", 1.0, [1.0, 0.99]))["built"]  # hand-made, no target
    unchecked = sc.split_check("differ", 1.0, _members("differ", 1.0, [1.0, 0.99]), threshold=None)
    assert unchecked["built"] and unchecked["distance"] is None  # stats.claims.split_distance: null
    assert not sc.split_check("differ", 1.0, _members("differ", 1.0, [1.0, 0.5]), threshold=0.6)["built"]


@pytest.mark.parametrize("rule, target, means, random_, best, built, floor_return, why", [
    # the default Ant: random actions 408, best checkpoint 826; similar at SAC's 355: under the floor
    ("similar", 355.1, [370.0, 360.0, 355.1], 408.0, 826.0, False, 512.5, "member below the floor: m2 returns 355.1"),
    # the same members a level higher: 0.25 of the way from 408 to 826 is 512.5, and 520 clears it
    ("similar", 520.0, [530.0, 540.0, 520.0], 408.0, 826.0, True, 512.5, ""),
    # the paper's similar members (~0.35 of the way from ~408 to 2024) clear it; so does its differ lead, whose
    # SAC (557, ~0.09 of the way) is weak by design and not checked
    ("similar", 996.0, [996.0, 963.0, 983.0], 408.0, 2024.0, True, 812.0, ""),
    ("differ", 2024.0, [2024.0, 1000.0, 557.0], 408.0, 2024.0, True, 812.0, ""),
    # a differ lead below the floor of a better checkpoint elsewhere in the task
    ("differ", 600.0, [600.0, 300.0, 150.0], 408.0, 1400.0, False, 656.0, "lead below the floor: m0 returns 600.0"),
    # negative returns (HalfCheetah, Pendulum): the same fractions of the way, in return units
    ("similar", -300.0, [-300.0, -280.0, -320.0], -1200.0, 170.0, True, -857.5, ""),
    ("similar", -1000.0, [-1000.0, -980.0, -1010.0], -1200.0, 170.0, False, -857.5, "m2 returns -1010.0"),
    # no checkpoint different from random actions (0.25 x |best|): neither scenario asks anything
    ("differ", 450.0, [450.0, 200.0, 100.0], 408.0, 450.0, False, 418.5, "no checkpoint stands above random actions"),
])
def test_floor(rule, target, means, random_, best, built, floor_return, why):
    split = sc.split_check(rule, target, _members(rule, target, means), random_return=random_, best_return=best)
    assert split["built"] is built, split
    assert split["floor"] == sc.FLOOR and split["floor_return"] == pytest.approx(floor_return)
    assert (why in split["reason"]) if why else split["reason"] == ""


def test_floor_unchecked_without_random_actions_or_with_floor_null():
    low = _members("similar", 355.1, [370.0, 360.0, 355.1])
    assert sc.split_check("similar", 355.1, low, random_return=None, best_return=826.0)["floor_return"] is None
    off = sc.split_check("similar", 355.1, low, random_return=408.0, best_return=826.0, floor=None)
    assert off["built"] and off["floor_return"] is None
    # the split is judged first: members that are not similar are named as such, whatever the floor
    wide = sc.split_check("similar", 355.1, _members("similar", 355.1, [528.2, 497.1, 355.1]),
                          random_return=408.0, best_return=826.0)
    assert not wide["built"] and "not similar" in wide["reason"]
    # split_distance null still checks the floor; the default best is the best member's return
    only_floor = sc.split_check("similar", 450.0, _members("similar", 450.0, [900.0, 880.0, 450.0]), threshold=None,
                                random_return=408.0)
    assert not only_floor["built"] and only_floor["floor_return"] == pytest.approx(531.0)
    assert "m2 returns 450.0, below 531.0" in only_floor["reason"]
    below = sc.split_check("similar", 370.0, low, threshold=None, random_return=408.0)
    assert not below["built"] and below["reason"].endswith("random actions 408.0 (needs to be above them)")


def test_cli_names_a_scenario_it_cannot_split(tmp_path, pendulum_zips, capsys):
    """One checkpoint an algorithm, two alike (100, 95) and one far (50). Differ: the second member has only its 95,
    0.05 x |100| from the lead's return. Similar: the common return is the lowest best, 50, and ppo's 100 is
    1.0 x |50| from it. Both files are written, and both are named as not built."""
    paths = [write_summary(tmp_path / "subpolicies" / f"{algo}-mlp" / "seed0", algo, "mlp", 0,
                           [(1000, pendulum_zips[algo], mean)])
             for algo, mean in (("ppo", 100.0), ("trpo", 95.0), ("sac", 50.0))]
    for rule, extra in (("differ", ["--fractions", "0.5", "0.275"]), ("similar", [])):
        out = tmp_path / f"{rule}.json"
        code = sc_main(["--name", rule, "--rule", rule, "--algos", "ppo", "trpo", "sac", *extra,
                        "--summaries", *map(str, paths), "--out", str(out)])
        printed = capsys.readouterr().out
        assert code == 0 and out.exists()
        assert f"{rule}: not built by its rule (members not {'different' if rule == 'differ' else 'similar'}" in printed
        assert "split" not in json.loads(out.read_text())  # the scenario file is the rule's choice alone
