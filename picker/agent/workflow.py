"""Snakemake helpers of the scenario, picker and baseline rules (workflow/rules/{scenarios,picker,baselines}.smk).

The rule files stay free of functions (``snakemake --lint``) and lambdas: they build one
:class:`PickerStage` from the checked config and pass its bound methods as input, params and
resources functions, each called with the job's ``wildcards``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from picker.agent.scenario import ScenarioError
from picker.envspec import EnvSpec
from picker.resources import EVAL_FPS, picker_train_fps, runtime_minutes



def check_scenarios(scenarios: dict[str, dict[str, Any]], algos: list[str], external_names: list[str]) -> None:
    """Raise :class:`ScenarioError` for a differ scenario whose fractions do not match the algos,
    a similar/differ scenario without algos, or a fixed scenario naming an unconfigured external member."""
    for name, spec in scenarios.items():
        where = f"config scenarios.{name}"
        if spec["rule"] in ("similar", "differ") and not algos:
            raise ScenarioError(f"{where}: rule {spec['rule']!r} picks among trained algos, but subpolicies.algos is empty")
        if spec["rule"] == "differ" and len(spec["fractions"]) != len(algos) - 1:
            raise ScenarioError(f"{where}: fractions {spec['fractions']} must have len(subpolicies.algos) - 1 = "
                                f"{len(algos) - 1} entries (one per algo after the leading one)")
        if spec["rule"] == "fixed":
            missing = [m for m in spec["members"] if m not in external_names]
            if missing:
                raise ScenarioError(f"{where}: members {missing} are not configured external sub-policies; "
                                    f"external.subpolicies names: {external_names}")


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

    def __post_init__(self) -> None:
        self.check()

    def check(self) -> None:
        """See :func:`check_scenarios`."""
        check_scenarios(self.scenarios, self.algos, self.external_names)

    # ---- scenarios ----
    def scenario_summaries(self, wildcards: Any) -> list[str]:
        """Summaries a scenario chooses from: trained sub-policies, or the external ones for ``fixed``."""
        if self.scenarios[wildcards.scenario]["rule"] == "fixed":
            return self.external_summaries(wildcards.env)
        return self.subpolicy_summaries(wildcards.env)

    def scenario_rule(self, wildcards: Any) -> str:
        return self.scenarios[wildcards.scenario]["rule"]

    def scenario_args(self, wildcards: Any) -> str:
        """Command-line options of the scenario's rule, from config ``scenarios.<name>``."""
        spec = self.scenarios[wildcards.scenario]
        if spec["rule"] == "fixed":
            return "--members " + " ".join(spec["members"])
        args = "--algos " + " ".join(self.algos)
        if spec["rule"] == "differ":
            args += " --fractions " + " ".join(str(float(f)) for f in spec["fractions"])
        return args

    # ---- pickers ----
    def update(self, wildcards: Any) -> str:
        return self.variants[wildcards.variant].get("update", "paper")

    def observe(self, wildcards: Any) -> str:
        return self.variants[wildcards.variant].get("observe", "current")

    def picker_runtime(self, wildcards: Any) -> int:
        """Minutes: training at the measured rate of its term, curve and final evaluations, times 2."""
        spec = self.specs[wildcards.env]
        budget = spec.budget(self.budget)["picker"]
        term = int(wildcards.term)
        fps = picker_train_fps(term)
        n_evals = -(-budget["timesteps"] // budget["eval_every"])
        eval_steps = (n_evals * self.evaluation["episodes"] + self.evaluation["final_episodes"]) * spec.max_episode_steps
        return runtime_minutes(budget["timesteps"] / fps + eval_steps / EVAL_FPS)

    # ---- baselines ----
    def baseline_runtime(self, wildcards: Any) -> int:
        """Minutes: the final evaluation's episodes at the evaluation rate, times 2."""
        steps = self.evaluation["final_episodes"] * self.specs[wildcards.env].max_episode_steps
        return runtime_minutes(steps / EVAL_FPS)
