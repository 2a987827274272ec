"""Configuration checks: the JSON schema plus what a schema cannot know (env specs, budgets), and the typed config.

The schema and its defaults are read by picker/schema.py. A section that a stage reads is checked by that
stage's module, which imports nothing of this package: ``external`` by picker/imports/sources.py,
``scenarios`` by picker/scenarios/checks.py (its typed entry, :class:`Scenario`, lives there too).

``check_config`` runs when the Snakefile is parsed, so a bad config fails before any job
starts, with a message naming the key, the bad value and what is accepted.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import re
from dataclasses import dataclass, field
from typing import Any

import jsonschema
import yaml

from picker.envspec import EnvSpec, SpecError, known_envs, load_spec
from picker.imports.sources import ExternalError, check_entries
from picker.scenarios.build import ScenarioError
from picker.scenarios.checks import (Scenario, check_envs, check_scenarios, expand_per_seed, member_sets, per_seed,
                                     scenario_entries)
from picker.schema import SCHEMA_PATH, config_schema, schema_default, schema_node


class ConfigError(ValueError):
    """A config value that cannot be used."""


def _where(error: jsonschema.ValidationError) -> str:
    return ".".join(str(p) for p in error.absolute_path) or "<top level>"


_SCALARS = ("integer", "number", "boolean", "null")  # the schema types a --config string may be coerced to


def _coerce_scalar(value: str, types: list[str]) -> Any:
    """A ``--config`` string as the first scalar type the schema allows that it parses as; else unchanged."""
    text = value.strip()
    for kind in types:
        if kind == "integer" and re.fullmatch(r"[+-]?\d+", text):
            return int(text)
        if kind == "number":
            try:
                return int(text) if re.fullmatch(r"[+-]?\d+", text) else float(text)
            except ValueError:
                continue
        if kind == "boolean" and text.lower() in ("true", "false"):
            return text.lower() == "true"
        if kind == "null" and text.lower() in ("null", "~", "none"):
            return None
    return value


def coerce_config(config: Any, schema: dict[str, Any] | None = None) -> Any:
    """Numbers, booleans and nulls inside ``--config`` values as the schema types them, in place.

    Snakemake parses a nested ``--config`` value with YAML's BaseLoader, so ``seeds='[0,1,2]'`` arrives as
    ``['0', '1', '2']`` and the schema would then refuse ``'0'`` as not an integer, hiding the real problem.
    A string is converted only where the schema expects a number, boolean or null and the string
    parses as one; everything else is left for the schema to judge (and name).
    """
    if schema is None:
        schema = yaml.safe_load(SCHEMA_PATH.read_text())
    types = schema.get("type", [])
    types = [types] if isinstance(types, str) else list(types)
    if isinstance(config, dict):
        props = schema.get("properties", {})
        extra = schema.get("additionalProperties")
        for key, value in list(config.items()):
            sub = props.get(key, extra if isinstance(extra, dict) else None)
            if sub is not None:
                config[key] = coerce_config(value, sub)
        return config
    if isinstance(config, list):
        items = schema.get("items")
        if isinstance(items, dict):
            for i, value in enumerate(config):
                config[i] = coerce_config(value, items)
        return config
    if isinstance(config, str) and "string" not in types:
        return _coerce_scalar(config, [t for t in types if t in _SCALARS])
    return config


def _validator(schema: dict[str, Any]) -> jsonschema.protocols.Validator:
    """A Draft 2020-12 validator that also fills every missing property's schema ``default`` into the objects
    it visits: the same technique, and so the same filled dict, as Snakemake's ``validate(config, schema)``."""
    base = jsonschema.Draft202012Validator
    check_properties = base.VALIDATORS["properties"]

    def properties_with_defaults(validator, properties, instance, schema):  # noqa: ANN001, ANN202
        if isinstance(instance, dict):
            for key, sub in properties.items():
                if isinstance(sub, dict) and "default" in sub:
                    instance.setdefault(key, copy.deepcopy(sub["default"]))
        yield from check_properties(validator, properties, instance, schema)

    return jsonschema.validators.extend(base, {"properties": properties_with_defaults})(schema)


def check_config(config: dict[str, Any], source: str = "config") -> dict[str, Any]:
    """Validate ``config`` (schema, env names, budgets, external entries, scenarios) and fill the schema's
    defaults into it, in place; return it, or raise ConfigError naming the key, the value and what is accepted.

    The schema runs once here: Snakemake's own ``validate()`` would run it again for the defaults alone."""
    errors = sorted(_validator(config_schema()).iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        lines = []
        for error in errors:
            accepted = ""
            if error.validator == "enum":
                accepted = f"; accepted: {error.validator_value}"
            lines.append(f"  {_where(error)}: {error.message}{accepted}")
        raise ConfigError(f"{source} is invalid:\n" + "\n".join(lines))
    known = known_envs()
    for name in config["envs"]:
        if name not in known:
            raise ConfigError(f"{source}: envs contains {name!r}, which has no spec in envs/; known environments: {', '.join(known)}")
        try:
            spec = load_spec(name)
            budget = spec.budget(config["budget"], config.get("budgets"))
            for algo in config["subpolicies"]["algos"]:
                if algo not in budget.get("subpolicy", {}):
                    raise SpecError(f"{spec.path}: budgets.{config['budget']}.subpolicy has no {algo!r}")
                spec.preset(config["subpolicies"]["preset"], algo)
        except SpecError as exc:
            raise ConfigError(f"{source}: {exc}") from exc
    try:
        check_entries(config.get("external"))  # one source each, pinned url/hub sources; opens no file
    except ExternalError as exc:
        raise ConfigError(f"{source}: {exc}") from exc
    external = config.get("external") or {}
    try:
        check_scenarios(config.get("scenarios") or {}, list(config["subpolicies"]["algos"]),
                        [e["name"] for e in external.get("subpolicies") or []],
                        archs=list(config["subpolicies"]["archs"]), seeds=[int(s) for s in config["seeds"]])
    except ScenarioError as exc:
        raise ConfigError(f"{source}: {exc}") from exc
    _check_audit(config, source)
    return config


def _check_audit(config: dict[str, Any], source: str) -> None:
    """A sequential audit takes seeds in order: picker.seeds must be consecutive and ascending (they are its first
    wave; later waves continue after the last), and max_seeds must hold at least the first wave."""
    audit = config.get("audit") or {}
    if not audit.get("sequential"):
        return
    seeds = [int(s) for s in (config.get("picker") or {}).get("seeds") or config["seeds"]]
    where = "picker.seeds" if (config.get("picker") or {}).get("seeds") else "seeds (picker.seeds not set)"
    if seeds != list(range(seeds[0], seeds[0] + len(seeds))):
        raise ConfigError(f"{source}: {where} is {seeds}; a sequential audit (audit.sequential: true) takes seeds in "
                          f"order, so its first wave must be consecutive ascending seeds, e.g. "
                          f"{list(range(seeds[0], seeds[0] + len(seeds)))}")
    if len(seeds) < 2:
        raise ConfigError(f"{source}: {where} is {seeds}; a sequential audit (audit.sequential: true) judges claims "
                          f"across runs, which needs a first wave of at least 2 seeds, e.g. [{seeds[0]}, {seeds[0] + 1}]")
    if int(audit["max_seeds"]) < len(seeds):
        raise ConfigError(f"{source}: audit.max_seeds is {audit['max_seeds']}, fewer than the {len(seeds)} seeds of "
                          f"the first wave ({where}: {seeds}); accepted: an integer >= {len(seeds)}")
    if seeds[0] + int(audit["max_seeds"]) - 1 > 99999:
        raise ConfigError(f"{source}: audit.max_seeds {audit['max_seeds']} from seed {seeds[0]} runs past seed 99999, "
                          f"the largest picker seed accepted")


@dataclass(frozen=True)
class Audit:
    """Config ``audit``: how the claims audit spends picker seeds (picker/stats/audit.py)."""

    sequential: bool
    wave: int
    max_seeds: int
    max_cpu_hours: float

    def looks(self, first: tuple[int, ...]) -> tuple[int, ...]:
        """The planned cumulative seed counts at which the audit looks: the first wave's, then ``wave`` more each
        time, the last capped at ``max_seeds``. A fixed design looks once, at the first wave."""
        n0 = len(first)
        if not self.sequential:
            return (n0,)
        return tuple(range(n0, self.max_seeds, self.wave)) + (self.max_seeds,) if n0 < self.max_seeds else (n0,)

    def seeds(self, first: tuple[int, ...]) -> tuple[int, ...]:
        """Every picker seed the audit may run, in the order it takes them."""
        return tuple(range(first[0], first[0] + self.looks(first)[-1])) if self.sequential else first


# ---- the typed config: built once from the checked dict, every default applied ----
def _fill_defaults(instance: Any, schema: dict[str, Any]) -> Any:
    """``instance`` with every schema default filled in, in place, creating a missing section whose properties
    have defaults (``stats: {}`` gets ``confidence: 0.95``, ...); a list's entries are filled one by one."""
    if isinstance(instance, dict):
        props = schema.get("properties", {})
        for key, sub in props.items():
            if key not in instance:
                if "default" in sub:
                    instance[key] = copy.deepcopy(sub["default"])
                elif "properties" in sub and "object" in (sub.get("type") or []):
                    instance[key] = {}
        extra = schema.get("additionalProperties")
        for key, value in instance.items():
            sub = props.get(key, extra if isinstance(extra, dict) else None)
            if sub is not None and value is not None:
                _fill_defaults(value, sub)
    elif isinstance(instance, list) and isinstance(schema.get("items"), dict):
        for value in instance:
            _fill_defaults(value, schema["items"])
    return instance


def with_defaults(key: str, value: Any) -> Any:
    """A copy of config section ``key`` (dotted, ``""`` for the whole config) with every schema default applied:
    the typed view's values, e.g. ``with_defaults("stats", {})``; ``value`` itself is left as it is."""
    return _fill_defaults(copy.deepcopy(value), schema_node(key))


@dataclass(frozen=True)
class Evaluation:
    """Config ``evaluation``: deterministic episodes and their reset seeds."""

    episodes: int
    final_episodes: int
    seed: int
    final_seed: int
    trace_episodes: int = 2
    """the first final episodes of every picker recorded step by step (trace.npz)"""


@dataclass(frozen=True)
class Variant:
    """One config ``picker.variants.<name>``: the picker's update rule and what it observes."""

    name: str
    update: str
    observe: str


#: the variant a config without ``picker.variants`` runs
DEFAULT_VARIANTS = {"paper": {"update": "paper", "observe": "current"}}


@dataclass(frozen=True)
class Config:
    """The checked config as named, typed values; build it with :func:`load_config` or :meth:`from_dict`.

    ``raw`` is the checked dict as the run recorded it (``results/config.json``'s ``config``, whose sha256
    outputs carry); every other field has its default applied, so no caller restates one.
    """

    raw: dict[str, Any]
    envs: tuple[str, ...]
    budget: str
    seeds: tuple[int, ...]
    budgets: dict[str, Any]
    threads: int
    algos: tuple[str, ...]
    archs: tuple[str, ...]
    preset: str
    subpolicy_envs: tuple[str, ...]
    evaluation: Evaluation
    scenarios: dict[str, Scenario]
    picker_seeds: tuple[int, ...]
    #: the picker seeds that get curve evaluations (the first ``picker.curve_seeds``; all when null)
    curve_seeds: tuple[int, ...]
    terms: tuple[int, ...]
    variants: dict[str, Variant]
    td_update: str
    stats: dict[str, Any]
    external: dict[str, Any]
    external_results: dict[str, Any]
    report_title: str | None
    #: ``report.videos``: the videos target is part of the run and the report embeds it
    report_videos: bool = False
    #: ``report.video_steps``: the videos render only the first N env steps (None: the whole episode)
    report_video_steps: int | None = None
    audit: Audit = Audit(False, 2, 12, 4.0)
    #: ``avx2`` (default), ``portable`` or ``machine``: which numerical paths jobs may choose by CPU (picker/reproducibility.py)
    reproducibility: str = field(default_factory=lambda: schema_default("reproducibility"))

    @classmethod
    def from_dict(cls, raw: dict[str, Any]) -> Config:
        """The typed view of an already checked config dict (see :func:`load_config`). A config the stats read
        to re-analyse published runs may lack what only training needs (algos, archs, terms): those are empty."""
        c = with_defaults("", raw)
        envs = tuple(c["envs"])
        picker = c["picker"]
        scenarios = {
            name: Scenario(name=name, rule=spec["rule"], envs=tuple(spec.get("envs") or envs),
                           fractions=tuple(float(f) for f in spec.get("fractions") or ()),
                           members=tuple(str(m) for m in spec.get("members") or ()),
                           algos=tuple(str(a) for a in spec.get("algos") or ()), role=spec.get("role"),
                           oracle=bool(spec["oracle"]), member_observation=str(spec.get("member_observation") or "env"))
            for name, spec in scenario_entries(c.get("scenarios") or {}).items()}
        if per_seed(c.get("scenarios") or {}):
            scenarios = expand_per_seed(scenarios, tuple(int(s) for s in c["seeds"]))
        variants = {name: Variant(name, v["update"], v["observe"])
                    for name, v in (picker.get("variants") or with_defaults("picker.variants", DEFAULT_VARIANTS)).items()}
        external = c.get("external") or with_defaults("external", {})
        picker_seeds = tuple(int(s) for s in picker.get("seeds") or c["seeds"])
        n_curve = picker.get("curve_seeds")
        return cls(
            raw=raw, envs=envs, budget=c["budget"], seeds=tuple(int(s) for s in c["seeds"]),
            # only the sections that set something: the schema's defaults leave an empty {picker: {}} behind
            budgets={k: v for k, v in (c.get("budgets") or {}).items() if v}, threads=int(c["threads"]),
            algos=tuple(c["subpolicies"].get("algos") or ()), archs=tuple(c["subpolicies"].get("archs") or ()),
            preset=c["subpolicies"]["preset"], subpolicy_envs=tuple(c["subpolicies"].get("envs") or envs),
            evaluation=Evaluation(**{k: int(c["evaluation"][k]) for k in ("episodes", "final_episodes", "seed", "final_seed",
                                                                          "trace_episodes") if k in c["evaluation"]}),
            scenarios=scenarios, picker_seeds=picker_seeds,
            curve_seeds=picker_seeds if n_curve is None else picker_seeds[:int(n_curve)],
            terms=tuple(int(k) for k in picker.get("terms") or ()), variants=variants, td_update=picker["td_update"],
            stats=c["stats"], external=external, external_results=c.get("external_results") or {"only": False},
            report_title=(c.get("report") or {}).get("title"),
            report_videos=bool((c.get("report") or {}).get("videos")),
            report_video_steps=(c.get("report") or {}).get("video_steps"),
            audit=Audit(**{k: v for k, v in (c.get("audit") or with_defaults("audit", {})).items()}),
            reproducibility=c["reproducibility"])

    @property
    def member_sets(self) -> dict[str, list[str]]:
        """With ``scenarios.per_seed``: scenario family -> its member sets (``similar`` -> ``similar-s0``, ...), in
        training-seed order; {} otherwise (:func:`picker.scenarios.checks.member_sets`)."""
        return member_sets(self.scenarios)

    @property
    def external_entries(self) -> list[dict[str, Any]]:
        """Config ``external.subpolicies``: one dict per external sub-policy (each with a ``name``)."""
        return list(self.external.get("subpolicies") or [])

    @property
    def task_envs(self) -> tuple[str, ...]:
        """The envs the claims are computed on, the *tasks* of the statistics across tasks: every env a scenario's
        pickers run on (none when ``external_results.only``) or an external picker run names, in the order of
        ``envs``; ``envs`` itself when there is none. Fixed by the config, so the stats rule's outputs are known
        before any job (:func:`picker.layout.stats_tables`)."""
        used = {str(run["env"]) for run in self.external_results.get("runs") or ()
                if isinstance(run, dict) and run.get("kind") == "picker" and run.get("env")}
        if not self.analysis_only:
            used |= {env for scenario in self.scenarios.values() for env in scenario.envs}
        if not used:
            return self.envs
        return tuple(env for env in self.envs if env in used) + tuple(sorted(used - set(self.envs)))

    @property
    def analysis_only(self) -> bool:
        """``external_results.only``: re-analyse published runs; nothing is trained or evaluated."""
        return bool(self.external_results.get("only"))

    @functools.cached_property
    def specs(self) -> dict[str, EnvSpec]:
        """The env spec of every configured env."""
        return {name: load_spec(name) for name in self.envs}

    def env_budget(self, env: str) -> dict[str, Any]:
        """``budgets.<budget>`` of ``env``'s spec with the config's ``budgets`` merged over it: the step
        counts this run uses (``{"picker": {timesteps, eval_every}, "subpolicy": {algo: {...}}}``)."""
        return self.specs[env].budget(self.budget, self.budgets)

    def _paper_budget(self, env: str) -> dict[str, Any] | None:
        """The spec's own ``paper`` budget (what the report compares this run's budget with), if it has one."""
        try:
            return self.specs[env].budget("paper")
        except SpecError:
            return None

    def resolved(self) -> dict[str, Any]:
        """What the run resolved from the config and the env specs, for ``results/config.json``: each env's
        budget (as used) and episode length, so that later stages read them instead of reopening the specs."""
        return {"budgets": {env: self.env_budget(env) for env in self.envs},
                "paper_budgets": {env: self._paper_budget(env) for env in self.envs},
                "max_episode_steps": {env: self.specs[env].max_episode_steps for env in self.envs},
                "picker_seeds": list(self.picker_seeds), "curve_seeds": list(self.curve_seeds),
                "audit_seeds": list(self.audit.seeds(self.picker_seeds)), "audit_looks": list(self.audit.looks(self.picker_seeds)), "subpolicy_envs": list(self.subpolicy_envs),
                "variants": {n: {"update": v.update, "observe": v.observe} for n, v in self.variants.items()}}


def load_config(config: dict[str, Any], source: str = "config") -> Config:
    """Type ``--config`` strings (:func:`coerce_config`), check everything and fill the schema's defaults
    (:func:`check_config`, in place), check that scenario members fit their envs' spaces, and return the
    typed :class:`Config`. The Snakefile calls this once; nothing is checked twice."""
    coerce_config(config)
    check_config(config, source)
    typed = Config.from_dict(config)
    try:
        check_envs(typed.scenarios, typed.specs, list(typed.subpolicy_envs), list(typed.algos))
    except ScenarioError as exc:
        raise ConfigError(f"{source}: {exc}") from exc
    return typed


def config_sha256(config: dict[str, Any]) -> str:
    """sha256 of the config's canonical JSON (sorted keys), as recorded in outputs."""
    return hashlib.sha256(json.dumps(config, sort_keys=True).encode()).hexdigest()
