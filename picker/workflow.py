"""Snakemake glue, in one place: the target lists and per-job functions of every stage's rules.

``workflow/rules/common.smk`` builds one :class:`Stages` from the typed config and names its parts;
the rule files (one per stage) use only those names, never a global another rule file defines, and
hold no functions or lambdas (``snakemake --lint``). Each method that takes ``wildcards`` is an input,
params or resources function of a rule. Paths come from :mod:`picker.layout`, job costs from
:mod:`picker.resources`; nothing here is checked again (:func:`picker.config.load_config` did that).
"""

from __future__ import annotations

import json
import os
import shlex
from collections.abc import Callable, Iterable
from types import SimpleNamespace
from typing import Any

from snakemake.io import apply_wildcards

from picker import layout
from picker.jobcpu import CPU_RECORD_VARIABLE
from picker.config import Config, Scenario
from picker.imports.fetch import DEFAULT_CACHE
from picker.imports.sources import REMOTE_KINDS, entry_where, parse_entry, source_kind
from picker.resources import EVAL_FPS, PICKER_EVAL_FPS, TRAIN_FPS, picker_train_fps, runtime_minutes
from picker.scenarios.build import ScenarioError, member_names, parse_member, summary_ref

#: measured on one core: one scenario of 15 configurations x 2 seeds x 2000 resamples took ~95 s of
#: statistics (rliable, mostly probability of improvement); the stats job's limit scales from it
STATS_SECONDS_PER_CONFIG_SEED_REP = 95 / (15 * 2 * 2000)


def record_job_cpu() -> None:
    """Have every job's command end its log with its own CPU line (:mod:`picker.jobcpu`); inherited by every job
    Snakemake starts."""
    os.environ[CPU_RECORD_VARIABLE] = "1"


class Stages:
    """What the rules of every stage need from the config, as values and per-job functions.

    Args:
        config: the typed, checked config.
        failed: whether a run folder holds a ``failed.json`` (a diverged run, left out of the targets
            until the record is deleted); the file system by default.
    """

    def __init__(self, config: Config, failed: Callable[[str], bool] | None = None) -> None:
        self.config = config
        self.failed = failed or (lambda folder: os.path.isfile(os.path.join(folder, layout.FAILED_JSON)))
        #: envs where some scenario runs (pickers, baselines, random actions)
        self.picker_envs = [e for e in config.envs if any(e in s.envs for s in config.scenarios.values())]
        #: every member name of every scenario (the ``member`` wildcard)
        self.members = sorted({m for name in config.scenarios for m in self.scenario_members(name)})
        #: rule -> expected seconds of one of its jobs (wildcards -> float), the figures its time limit
        #: comes from; tools/scale_estimate.py sums them into CPU-hours
        self.expected_seconds: dict[str, Callable[[Any], float]] = {
            "subpolicies": self.train_seconds,
            "imports_convert": self.import_seconds,
            "pickers": self.picker_seconds,
            **{f"baselines_{kind}": self.baseline_seconds
               for kind in ("member", "random_picker", "random_actions", "oracle")},
            **{rule: self.batch_seconds for rule, _, _ in self.baseline_batches()},
        }

    # ---- values the rules and wildcard constraints use ----
    def wildcard_values(self) -> dict[str, list[Any]]:
        """Wildcard -> the configured values it may take."""
        c = self.config
        return {"env": list(c.envs), "algo": list(c.algos), "arch": list(c.archs),
                "seed": sorted(set(c.seeds) | set(c.audit.seeds(c.picker_seeds))), "scenario": list(c.scenarios),
                "variant": list(c.variants), "term": list(c.terms), "member": self.members,
                "name": [e["name"] for e in c.external_entries]}

    def scenario(self, wildcards: Any) -> Scenario:
        return self.config.scenarios[wildcards.scenario]

    def scenario_algos(self, name: str) -> list[str]:
        """The trained algos a similar/differ scenario draws its members from: its own ``algos``, else every one of
        ``subpolicies.algos``."""
        return list(self.config.scenarios[name].algos or self.config.algos)

    def scenario_members(self, name: str) -> list[str]:
        """Member names of a scenario: listed in the config (slashes mapped to dashes), or one per algorithm it
        draws from (:meth:`scenario_algos`)."""
        return member_names(list(self.config.scenarios[name].members) or self.scenario_algos(name))

    # ---- sub-policies ----
    def train_budget(self, wildcards: Any) -> dict[str, int]:
        """``budgets.<budget>.subpolicy.<algo>`` of the env: ``{timesteps, checkpoint_every}``."""
        return self.config.env_budget(wildcards.env)["subpolicy"][wildcards.algo]

    def train_timesteps(self, wildcards: Any) -> int:
        return int(self.train_budget(wildcards)["timesteps"])

    def train_checkpoint_every(self, wildcards: Any) -> int:
        return int(self.train_budget(wildcards)["checkpoint_every"])

    def train_seconds(self, wildcards: Any) -> float:
        """Expected seconds of one sub-policy job: its training steps at TRAIN_FPS plus every checkpoint's
        ``evaluation.episodes`` full-length episodes at EVAL_FPS."""
        budget = self.train_budget(wildcards)
        n_evals = budget["timesteps"] // budget["checkpoint_every"]
        eval_steps = n_evals * self.config.evaluation.episodes * self.config.specs[wildcards.env].max_episode_steps
        return budget["timesteps"] / TRAIN_FPS[wildcards.algo] + eval_steps / EVAL_FPS

    def train_runtime(self, wildcards: Any) -> int:
        return runtime_minutes(self.train_seconds(wildcards))

    # ---- imports ----
    def import_index(self, wildcards: Any) -> int:
        """Position of the entry named ``{name}`` in ``external.subpolicies`` (for messages)."""
        return [e["name"] for e in self.config.external_entries].index(wildcards.name)

    def import_entry_json(self, wildcards: Any) -> str:
        """The entry, as JSON for ``python -m picker imports ... --entry-json``."""
        return json.dumps(self.config.external_entries[self.import_index(wildcards)], sort_keys=True)

    def import_is_remote(self, wildcards: Any) -> bool:
        """Whether the entry is fetched (``url:``/``hub:``) rather than named by local paths."""
        i = self.import_index(wildcards)
        entry = self.config.external_entries[i]
        return source_kind(entry, entry_where(entry, i)) in REMOTE_KINDS

    def import_source_files(self, wildcards: Any) -> list[str]:
        """Files the entry opens (model zip, zoo config.yml, normalisation file): Snakemake reports a missing
        one before any job starts and reruns the import when one changes. A bad entry fails here, at DAG time.
        A url/hub entry's input is its fetch receipt (plus a local normalization file, if named)."""
        i = self.import_index(wildcards)
        raw = self.config.external_entries[i]
        if self.import_is_remote(wildcards):
            receipt = layout.EXTERNAL_SOURCE_JSON.format(name=wildcards.name)
            return [receipt] + ([raw["normalization"]] if raw.get("normalization") else [])
        entry = parse_entry(raw, i, self.config.specs[wildcards.env].id)
        return [str(p) for p in entry.files.values()]

    def import_fetched_arg(self, wildcards: Any) -> str:
        """``--fetched <receipt>`` for a url/hub entry's import, else nothing."""
        if not self.import_is_remote(wildcards):
            return ""
        return f"--fetched {layout.EXTERNAL_SOURCE_JSON.format(name=wildcards.name)}"

    def import_cache_dir(self, wildcards: Any = None) -> str:
        """The download cache (``external.cache``, default ``~/.cache/picker-bench``), ``~`` expanded."""
        return os.path.expanduser(self.config.external.get("cache") or DEFAULT_CACHE)

    def import_sha256_policy(self, wildcards: Any = None) -> str:
        return str(self.config.external["sha256_policy"])

    def import_tolerance_arg(self, wildcards: Any) -> str:
        tolerance = self.config.external.get("tolerance")
        return "" if tolerance is None else f"--tolerance {float(tolerance)}"

    def import_seconds(self, wildcards: Any) -> float:
        """Expected seconds of one import job: the evaluation episodes at EVAL_FPS plus a minute of loading."""
        return self.config.evaluation.episodes * self.config.specs[wildcards.env].max_episode_steps / EVAL_FPS + 60

    def import_runtime(self, wildcards: Any) -> int:
        return runtime_minutes(self.import_seconds(wildcards))

    # ---- scenarios ----
    def scenario_summaries(self, wildcards: Any) -> list[str]:
        """Summaries a scenario chooses from: for similar/differ every trained sub-policy's of the algos it draws
        from (:meth:`scenario_algos`; a member set of ``scenarios.per_seed``: those of its training seed alone); for
        ``fixed``,
        exactly its members' (trained runs and external ones), in member order.

        Raises :class:`ScenarioError` if a member has no summary for ``wildcards.env`` (an external
        sub-policy configured for another env)."""
        spec = self.scenario(wildcards)
        if spec.rule != "fixed":
            return self.subpolicy_summaries(wildcards.env, seed=spec.member_seed, algos=self.scenario_algos(spec.name))
        out = []
        for given in spec.members:
            ref = parse_member(given, where=f"config scenarios.{spec.name}.members")
            env = ref.env or wildcards.env  # a member trained on another env comes from that env's run
            available = {summary_ref(p): p for p in self.subpolicy_summaries(env)}
            available.update({summary_ref(p): p for p in self.external_summaries(env)})
            lookup = given if ref.source == "external" else ref.run
            if lookup not in available:
                raise ScenarioError(f"config scenarios.{spec.name}: member {given!r} has no summary for env "
                                    f"{env!r}; available there: {sorted(available)}")
            if available[lookup] not in out:
                out.append(available[lookup])
        return out

    def scenario_rule(self, wildcards: Any) -> str:
        return self.scenario(wildcards).rule

    def scenario_args(self, wildcards: Any) -> str:
        """Command-line options of the scenario's rule, from config ``scenarios.<name>``."""
        spec = self.scenario(wildcards)
        # only when set: the default (env) leaves the commands, and so the results, of existing runs as they were
        observe = " --member-observation own" if spec.member_observation == "own" else ""
        if spec.rule == "fixed":
            return (f"--env {shlex.quote(wildcards.env)} --members " + " ".join(shlex.quote(m) for m in spec.members)
                    + observe)
        args = "--algos " + " ".join(self.scenario_algos(spec.name))
        if spec.algos:  # recorded beside them, for the report; without them the command is as it was
            args += " --subpolicy-algos " + " ".join(self.config.algos)
        if spec.rule == "differ":
            args += " --fractions " + " ".join(str(float(f)) for f in spec.fractions)
        return args + observe

    # ---- pickers ----
    def picker_budget(self, wildcards: Any) -> dict[str, int]:
        """``budgets.<budget>.picker`` of the env: ``{timesteps, eval_every}`` (env steps)."""
        return self.config.env_budget(wildcards.env)["picker"]

    def picker_timesteps(self, wildcards: Any) -> int:
        return int(self.picker_budget(wildcards)["timesteps"])

    def picker_eval_every(self, wildcards: Any) -> int:
        return int(self.picker_budget(wildcards)["eval_every"])

    def picker_eval_episodes(self, wildcards: Any) -> int:
        """Greedy episodes per picker curve point: the budget's ``picker.eval_episodes``, else ``evaluation.episodes``."""
        return int(self.picker_budget(wildcards).get("eval_episodes", self.config.evaluation.episodes))

    def picker_curve(self, wildcards: Any) -> str:
        """``--no-curve`` for a seed past ``picker.curve_seeds``: its final evaluation is all the claims use."""
        return "" if int(wildcards.seed) in self.config.curve_seeds else " --no-curve"

    def update(self, wildcards: Any) -> str:
        return self.config.variants[wildcards.variant].update

    def observe(self, wildcards: Any) -> str:
        return self.config.variants[wildcards.variant].observe

    def picker_seconds(self, wildcards: Any) -> float:
        """Expected seconds of one picker job: training at the measured rate of its term, then its curve
        points (none past ``picker.curve_seeds``) and final evaluation as full-length episodes at the evaluation
        rate (picker/resources.py)."""
        budget = self.picker_budget(wildcards)
        evaluation = self.config.evaluation
        n_evals = -(-budget["timesteps"] // budget["eval_every"]) if int(wildcards.seed) in self.config.curve_seeds else 0
        episodes = n_evals * self.picker_eval_episodes(wildcards) + evaluation.final_episodes
        eval_steps = episodes * self.config.specs[wildcards.env].max_episode_steps
        return budget["timesteps"] / picker_train_fps(int(wildcards.term)) + eval_steps / PICKER_EVAL_FPS

    def picker_runtime(self, wildcards: Any) -> int:
        return runtime_minutes(self.picker_seconds(wildcards))

    # ---- baselines ----
    def baseline_seconds(self, wildcards: Any) -> float:
        """Expected seconds of one baseline job: the final evaluation's episodes at the evaluation rate."""
        steps = self.config.evaluation.final_episodes * self.config.specs[wildcards.env].max_episode_steps
        return steps / PICKER_EVAL_FPS

    def baseline_runtime(self, wildcards: Any) -> int:
        return runtime_minutes(self.baseline_seconds(wildcards))

    def baseline_batches(self) -> list[tuple[str, list[str], list[str]]]:
        """(rule, scenarios, members) of the batch rules (workflow/rules/baselines.smk): one job runs every
        member alone and every term's random picker of one scenario and first-wave seed. A rule's outputs name
        its members, so scenarios are grouped by their member list: ``baselines_batch``, then ``_2``, ..."""
        groups: dict[tuple[str, ...], list[str]] = {}
        for name in self.config.scenarios:
            groups.setdefault(tuple(self.scenario_members(name)), []).append(name)
        return [("baselines_batch" + (f"_{i + 1}" if i else ""), scenarios, list(members))
                for i, (members, scenarios) in enumerate(groups.items())]

    def batch_seconds(self, wildcards: Any) -> float:
        """Expected seconds of one batch job: its baselines' (the scenario's members, then one random picker a
        term), the start-up paid once."""
        return (len(self.scenario_members(wildcards.scenario)) + len(self.config.terms)) * self.baseline_seconds(wildcards)

    def batch_runtime(self, wildcards: Any) -> int:
        return runtime_minutes(self.batch_seconds(wildcards))

    def baseline_seed_values(self) -> tuple[list[int], list[int]]:
        """(seeds whose members and random pickers run in batches, seeds whose run one job each). The first wave
        (``picker.seeds``) asks for every baseline of every scenario, so a batch computes exactly what is asked; a
        later wave of the sequential audit asks for only what its open claims need, so its baselines run alone
        (a batch would compute more than the audit planned)."""
        first = list(self.config.picker_seeds)
        later = sorted(set(self.config.audit.seeds(self.config.picker_seeds)) - set(first))
        return first, later

    # ---- stats ----
    def stats_runtime(self) -> int:
        """Time limit (minutes) of the stats job: the bootstrap's cost grows with configurations x seeds x
        resamples (STATS_SECONDS_PER_CONFIG_SEED_REP), with a 4x margin and at least 10 minutes."""
        c = self.config
        configs = max(1, len(c.scenarios)) * (len(c.variants) * len(c.terms) * 2 + len(self.members) + 1)
        seconds = configs * len(c.picker_seeds) * int(c.stats["bootstrap_reps"]) * STATS_SECONDS_PER_CONFIG_SEED_REP
        return max(10, int(4 * seconds / 60) + 1)

    def stats_external_files(self) -> list[str]:
        """The files named by config ``external_results.runs`` (runs in foreign layouts)."""
        return [entry["path"] for entry in self.config.external_results.get("runs") or []]

    def stats_inputs(self, wildcards: Any = None) -> dict[str, Any]:
        """Every evaluation output the stats stage reads, by kind (none when only published runs are analysed)."""
        if self.config.analysis_only:
            return {}
        return {"config": layout.CONFIG_JSON, "subpolicies": self.subpolicy_summaries(), "failed": self.failed_records(),
                "external": self.external_summaries(), "scenarios": self.scenario_files(),
                "pickers": self.picker_finals(), "baselines": self.baseline_finals()}

    # ---- targets, stage by stage ----
    def _envs(self, env: str | None) -> list[str]:
        return [env] if env else list(self.config.envs)

    def subpolicy_dirs(self, env: str | None = None, seed: int | None = None,
                       algos: Iterable[str] | None = None) -> list[str]:
        """Run folders of the trained sub-policies (of ``env``; of training seed ``seed`` alone, None: every seed; of
        ``algos`` alone, None: every trained algo), in config order."""
        c = self.config
        wanted = set(c.algos if algos is None else algos)
        return [layout.SUBPOLICY_DIR.format(env=e, algo=a, arch=r, seed=s) for e in self._envs(env)
                if e in c.subpolicy_envs for a in c.algos if a in wanted for r in c.archs for s in c.seeds
                if seed is None or s == seed]

    def seeded_runs(self, seeds: Iterable[int], env: str | None = None) -> list[tuple[str, dict[str, Any]]]:
        """(kind, identity fields) of every picker and baseline run at ``seeds``: what one picker seed costs."""
        c = self.config
        out: list[tuple[str, dict[str, Any]]] = []
        for e in self._envs(env):
            if e not in self.picker_envs:
                continue
            for name, s in c.scenarios.items():
                if e not in s.envs:
                    continue
                for d in seeds:
                    out += [("picker", dict(env=e, scenario=name, variant=v, term=k, seed=d))
                            for v in c.variants for k in c.terms]
                    out += [("member", dict(env=e, scenario=name, member=m, seed=d)) for m in self.scenario_members(name)]
                    out += [("random_picker", dict(env=e, scenario=name, term=k, seed=d)) for k in c.terms]
                    out += [("oracle", dict(env=e, scenario=name, seed=d))] if s.oracle else []
            out += [("random_actions", dict(env=e, seed=d)) for d in seeds]
        return out

    def job_seconds(self, kind: str, fields: dict[str, Any]) -> float:
        """Expected seconds of one run of ``kind`` (picker or baseline) with identity ``fields`` (seed included or not:
        a seed past the curve seeds runs no curve evaluations, so the default is such a seed)."""
        wildcards = SimpleNamespace(**{"seed": -1, **fields})
        return self.expected_seconds["pickers" if kind == "picker" else f"baselines_{kind}"](wildcards)

    def member_set_cost(self, env: str, scenario: str) -> float:
        """What one more member set like ``scenario`` (``scenarios.per_seed``) on ``env`` costs beyond its picker
        seeds, in picker seeds: the expected seconds of training one seed's sub-policies (every algo and arch) over
        those of one picker seed's runs of the set (its pickers at every variant and term, and its baselines)."""
        c = self.config
        train = sum(self.train_seconds(SimpleNamespace(env=env, algo=a)) for a in c.algos for _ in c.archs)
        seed = sum(self.job_seconds(kind, fields) for kind, fields in self.seeded_runs([-1], env)
                   if fields.get("scenario") == scenario)
        return train / seed if seed > 0 else float("nan")

    def first_wave_seconds(self) -> float:
        """Expected CPU-seconds of everything the first wave of picker seeds runs, sub-policies included."""
        c = self.config
        train = sum(self.train_seconds(SimpleNamespace(env=e, algo=a)) for e in c.subpolicy_envs if e in c.envs
                    for a in c.algos for _ in c.archs for _ in c.seeds)
        return train + sum(self.job_seconds(kind, fields) for kind, fields in self.seeded_runs(c.picker_seeds))

    def picker_dirs(self, env: str | None = None) -> list[str]:
        return [layout.PICKER_DIR.format(**fields) for kind, fields in self.seeded_runs(self.config.picker_seeds, env)
                if kind == "picker"]

    def failed_records(self) -> list[str]:
        """The failed.json of every configured run that diverged."""
        return [os.path.join(d, layout.FAILED_JSON) for d in self.subpolicy_dirs() + self.picker_dirs() if self.failed(d)]

    def subpolicy_summaries(self, env: str | None = None, seed: int | None = None,
                            algos: Iterable[str] | None = None) -> list[str]:
        return [f"{d}/summary.json" for d in self.subpolicy_dirs(env, seed, algos) if not self.failed(d)]

    def external_for(self, env: str) -> list[dict[str, Any]]:
        """External sub-policies usable on ``env``: those naming no env, or naming this one (its spec name, or
        its gymnasium id when the spec adds no wrappers: a lame ant's spec shares the ant's id, not its spaces)."""
        entries = self.config.external_entries
        spec = self.config.specs[env] if entries else None
        return [x for x in entries if x.get("env") in (None, env) or (x.get("env") == spec.id and not spec.wrappers)]

    def external_summaries(self, env: str | None = None) -> list[str]:
        return [layout.run_file("external", env=e, name=x["name"]) for e in self._envs(env) for x in self.external_for(e)]

    def scenario_files(self, env: str | None = None) -> list[str]:
        return [layout.SCENARIO_JSON.format(env=e, scenario=name) for e in self._envs(env)
                for name, s in self.config.scenarios.items() if e in s.envs]

    def picker_finals(self, env: str | None = None) -> list[str]:
        return [f"{d}/final.json" for d in self.picker_dirs(env) if not self.failed(d)]

    def baseline_finals(self, env: str | None = None) -> list[str]:
        return [layout.run_file(kind, **fields) for kind, fields in self.seeded_runs(self.config.picker_seeds, env)
                if kind != "picker"]

    def video_terms(self) -> list[int]:
        """The picking terms the videos show: the smallest and the middle one (``terms[len // 2]`` sorted)."""
        terms = sorted(self.config.terms)
        return list(dict.fromkeys([terms[0], terms[len(terms) // 2]])) if terms else []

    def video_files(self) -> list[str]:
        """The videos target: episode 0 of the first picker seed of every scenario's picker (first variant) at
        :meth:`video_terms`, and of its oracle where it has one; pickers that diverged have none."""
        c = self.config
        if c.analysis_only or not c.picker_seeds or not c.variants:
            return []
        seed, variant = c.picker_seeds[0], next(iter(c.variants))
        out = []
        for e in self.picker_envs:
            for name, s in c.scenarios.items():
                if e not in s.envs:
                    continue
                for k in self.video_terms():
                    folder = layout.PICKER_DIR.format(env=e, scenario=name, variant=variant, term=k, seed=seed)
                    if not self.failed(folder):
                        out.append(layout.PICKER_VIDEO.format(env=e, scenario=name, variant=variant, term=k, seed=seed))
                if s.oracle:
                    out.append(layout.ORACLE_VIDEO.format(env=e, scenario=name, seed=seed))
        return out

    def video_steps_arg(self, wildcards: Any = None) -> str:
        """The watch command's ``--steps`` option for ``report.video_steps`` ("" for the whole episode)."""
        steps = self.config.report_video_steps
        return f" --steps {int(steps)}" if steps else ""

    def report_videos(self, wildcards: Any = None) -> list[str]:
        """The videos the report embeds: :meth:`video_files` when ``report.videos`` is on, else none."""
        return self.video_files() if self.config.report_videos else []

    def report_video_args(self, wildcards: Any = None) -> str:
        """The report command's ``--videos`` option ("" without videos)."""
        videos = self.report_videos()
        return (" --videos " + " ".join(shlex.quote(v) for v in videos)) if videos else ""

    def all_targets(self) -> list[str]:
        report = [f"{layout.REPORT_DIR}/report.html", f"{layout.REPORT_DIR}/report.pdf"]
        if self.config.analysis_only:
            # re-analysing published runs: statistics and report only, nothing trained or evaluated
            return [layout.STATS_JSON] + report
        return ([layout.CONFIG_JSON] + self.subpolicy_summaries() + self.external_summaries() + self.scenario_files()
                + self.picker_finals() + self.baseline_finals() + [layout.STATS_JSON] + self.report_videos() + report)


def stage_benchmarks(rules: Iterable[Any], products: Iterable[str], exclude: Iterable[str] = ()) -> list[str]:
    """Benchmark TSV paths of the jobs that produce ``products`` (concrete file paths).

    For each rule with a ``benchmark:``, every product one of its outputs matches gives the
    wildcards of that job's benchmark file; rules without wildcards count when any output is
    requested. Nothing about other stages' path patterns is repeated here.
    """
    products = list(products)
    skip = set(exclude)
    found: set[str] = set()
    for rule in rules:
        if rule.name in skip or not rule.benchmark or callable(rule.benchmark):
            continue
        pattern = str(rule.benchmark)
        for path in products:
            for output in rule.output:
                match = output.match(path)
                if match:
                    found.add(apply_wildcards(pattern, match.groupdict()) if rule.wildcard_names else pattern)
                    break
    return sorted(found)
