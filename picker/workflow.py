"""Snakemake glue: the per-job functions of every stage's rules (workflow/rules/*.smk), in one place.

The rule files stay free of functions (``snakemake --lint``) and lambdas: they build one
:class:`PickerStage` from the checked config and pass its bound methods as input, params and
resources functions, each called with the job's ``wildcards``.
"""

from __future__ import annotations

import shlex
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from picker.scenarios.build import ScenarioError, parse_member, summary_ref
from picker.scenarios.checks import check_envs, check_scenarios
from picker.envspec import EnvSpec
import json
import os
from collections.abc import Iterable

from snakemake.io import apply_wildcards

from picker.imports.fetch import DEFAULT_CACHE, FETCHED_JSON
from picker.imports.sources import REMOTE_KINDS, entry_where, parse_entry, source_kind
from picker.resources import EVAL_FPS, PICKER_EVAL_FPS, picker_train_fps, runtime_minutes



@dataclass
class PickerStage:
    """The config values the three stages read, and the per-job functions of their rules.

    Args:
        scenarios: config ``scenarios`` ({name: {rule, fractions?, members?}}).
        algos: config ``subpolicies.algos`` (members of similar/differ scenarios, in this order).
        variants: config ``picker.variants`` ({name: {update, observe}}).
        specs: env specs by name; their ``budgets.<budget>.picker`` sizes the jobs.
        budget: config ``budget``.
        evaluation: config ``evaluation`` (episodes, final_episodes).
        subpolicy_summaries, external_summaries: common.smk's target lists, by env.
        external_names: names of the configured external sub-policies (config ``external.subpolicies``).
        archs, seeds: config ``subpolicies.archs`` and ``seeds`` (trained runs a fixed scenario may name).
        budget_overrides: config ``budgets`` (merged over each spec's budget).
        subpolicy_envs: config ``subpolicies.envs`` (default: every env of ``specs``).

    Construction checks what the schema cannot (see :meth:`check`), so a bad scenario fails when
    the DAG is built, before any job runs.
    """

    scenarios: dict[str, dict[str, Any]]
    algos: list[str]
    variants: dict[str, dict[str, str]]
    specs: dict[str, EnvSpec]
    budget: str
    evaluation: dict[str, Any]
    subpolicy_summaries: Callable[[str], list[str]]
    external_summaries: Callable[[str], list[str]]
    external_names: list[str] = field(default_factory=list)
    archs: list[str] = field(default_factory=list)
    seeds: list[int] = field(default_factory=list)
    budget_overrides: dict[str, Any] = field(default_factory=dict)
    subpolicy_envs: list[str] | None = None

    def __post_init__(self) -> None:
        self.check()

    def check(self) -> None:
        """See :func:`check_scenarios` and :func:`check_envs`."""
        check_scenarios(self.scenarios, self.algos, self.external_names, self.archs, self.seeds)
        check_envs(self.scenarios, self.specs, list(self.subpolicy_envs or self.specs), self.algos)

    # ---- scenarios ----
    def scenario_summaries(self, wildcards: Any) -> list[str]:
        """Summaries a scenario chooses from: every trained sub-policy's for similar/differ; for ``fixed``,
        exactly its members' (trained runs from ``subpolicy_summaries``, external ones from
        ``external_summaries``), in member order.

        Raises :class:`ScenarioError` if a member has no summary for ``wildcards.env`` (an external
        sub-policy configured for another env)."""
        spec = self.scenarios[wildcards.scenario]
        if spec["rule"] != "fixed":
            return self.subpolicy_summaries(wildcards.env)
        out = []
        for given in spec["members"]:
            ref = parse_member(given, where=f"config scenarios.{wildcards.scenario}.members")
            env = ref.env or wildcards.env  # a member trained on another env comes from that env's run
            available = {summary_ref(p): p for p in self.subpolicy_summaries(env)}
            available.update({summary_ref(p): p for p in self.external_summaries(env)})
            lookup = given if ref.source == "external" else ref.run
            if lookup not in available:
                raise ScenarioError(f"config scenarios.{wildcards.scenario}: member {given!r} has no summary for env "
                                    f"{env!r}; available there: {sorted(available)}")
            if available[lookup] not in out:
                out.append(available[lookup])
        return out

    def scenario_rule(self, wildcards: Any) -> str:
        return self.scenarios[wildcards.scenario]["rule"]

    def scenario_args(self, wildcards: Any) -> str:
        """Command-line options of the scenario's rule, from config ``scenarios.<name>``."""
        spec = self.scenarios[wildcards.scenario]
        if spec["rule"] == "fixed":
            return (f"--env {shlex.quote(wildcards.env)} --members "
                    + " ".join(shlex.quote(str(m)) for m in spec["members"]))
        args = "--algos " + " ".join(self.algos)
        if spec["rule"] == "differ":
            args += " --fractions " + " ".join(str(float(f)) for f in spec["fractions"])
        return args

    # ---- pickers ----
    def update(self, wildcards: Any) -> str:
        return self.variants[wildcards.variant].get("update", "paper")

    def observe(self, wildcards: Any) -> str:
        return self.variants[wildcards.variant].get("observe", "current")

    def picker_seconds(self, wildcards: Any) -> float:
        """Expected seconds of one picker job: training at the measured rate of its term, then its curve
        points and final evaluation as full-length episodes at the evaluation rate (picker/resources.py)."""
        spec = self.specs[wildcards.env]
        budget = spec.budget(self.budget, self.budget_overrides)["picker"]
        term = int(wildcards.term)
        fps = picker_train_fps(term)
        n_evals = -(-budget["timesteps"] // budget["eval_every"])
        eval_steps = (n_evals * self.evaluation["episodes"] + self.evaluation["final_episodes"]) * spec.max_episode_steps
        return budget["timesteps"] / fps + eval_steps / PICKER_EVAL_FPS

    def picker_runtime(self, wildcards: Any) -> int:
        """Time limit (minutes) of a picker job, from :meth:`picker_seconds`."""
        return runtime_minutes(self.picker_seconds(wildcards))

    # ---- baselines ----
    def baseline_seconds(self, wildcards: Any) -> float:
        """Expected seconds of one baseline job: the final evaluation's episodes at the evaluation rate."""
        return self.evaluation["final_episodes"] * self.specs[wildcards.env].max_episode_steps / PICKER_EVAL_FPS

    def baseline_runtime(self, wildcards: Any) -> int:
        """Time limit (minutes) of a baseline job, from :meth:`baseline_seconds`."""
        return runtime_minutes(self.baseline_seconds(wildcards))


@dataclass
class ExternalStage:
    """Config values of the import stage and the per-job functions of ``imports_convert``.

    Args:
        entries: config ``external.subpolicies`` (each with a ``name``).
        specs: env specs by name (the zoo folder layout uses the env id; episode length sizes the job).
        evaluation: config ``evaluation`` (``episodes``).
        tolerance: config ``external.tolerance``, the default absolute tolerance of ``expected_return``.
        cache: config ``external.cache``, where url downloads and trust-on-first-use records live.
        sha256_policy: config ``external.sha256_policy`` (an entry's own ``sha256_policy`` wins).
    """

    entries: list[dict[str, Any]]
    specs: dict[str, EnvSpec]
    evaluation: dict[str, Any]
    tolerance: float | None = None
    cache: str | None = None
    sha256_policy: str | None = None

    def index(self, wildcards: Any) -> int:
        """Position of the entry named ``{name}`` (for messages)."""
        return [e["name"] for e in self.entries].index(wildcards.name)

    def entry_json(self, wildcards: Any) -> str:
        """The entry, as JSON for ``python -m picker imports convert --entry-json``."""
        return json.dumps(self.entries[self.index(wildcards)], sort_keys=True)

    def is_remote(self, wildcards: Any) -> bool:
        """Whether the entry is fetched (``url:``/``hub:``) rather than named by local paths."""
        i = self.index(wildcards)
        return source_kind(self.entries[i], entry_where(self.entries[i], i)) in REMOTE_KINDS

    def source_files(self, wildcards: Any) -> list[str]:
        """Files the entry opens (model zip, zoo config.yml, normalisation file): Snakemake reports a missing
        one before any job starts and reruns the import when one changes. A bad entry fails here, at DAG time.
        A url/hub entry's input is its fetch receipt (plus a local normalization file, if named)."""
        i = self.index(wildcards)
        raw = self.entries[i]
        if self.is_remote(wildcards):
            return [FETCHED_JSON.format(name=wildcards.name)] + ([raw["normalization"]] if raw.get("normalization") else [])
        entry = parse_entry(raw, i, self.specs[wildcards.env].id)
        return [str(p) for p in entry.files.values()]

    def fetched_arg(self, wildcards: Any) -> str:
        """``--fetched <receipt>`` for a url/hub entry's import, else nothing."""
        return f"--fetched {FETCHED_JSON.format(name=wildcards.name)}" if self.is_remote(wildcards) else ""

    def cache_dir(self, wildcards: Any = None) -> str:
        """The download cache (``external.cache``, default ``~/.cache/picker-bench``), ``~`` expanded."""
        return os.path.expanduser(self.cache or DEFAULT_CACHE)

    def policy(self, wildcards: Any = None) -> str:
        return self.sha256_policy or "require"

    def tolerance_arg(self, wildcards: Any) -> str:
        return "" if self.tolerance is None else f"--tolerance {float(self.tolerance)}"

    def seconds(self, wildcards: Any) -> float:
        """Expected seconds of one import job: the evaluation episodes at EVAL_FPS plus a minute of loading."""
        return int(self.evaluation["episodes"]) * self.specs[wildcards.env].max_episode_steps / EVAL_FPS + 60

    def runtime(self, wildcards: Any) -> int:
        """Time limit (minutes) of an import job, from :meth:`seconds` (picker.resources limits)."""
        return runtime_minutes(self.seconds(wildcards))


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
