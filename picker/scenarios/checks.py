"""Checks of config ``scenarios`` that the schema cannot make: members that exist, envs that fit.

They run once, when the config is loaded (:func:`picker.config.load_config`), so a bad scenario fails
before any job starts, naming the key, the value and what is accepted.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from picker.envspec import EnvSpec
from picker.scenarios.build import ScenarioError, parse_member


@dataclass(frozen=True)
class Scenario:
    """One config ``scenarios.<name>``, with ``envs`` resolved (default: every configured env)."""

    name: str
    rule: str
    envs: tuple[str, ...]
    fractions: tuple[float, ...] = ()
    members: tuple[str, ...] = ()
    #: ``algos`` of a similar/differ scenario: the trained algos it draws its members from, in member order;
    #: () when the config names none (the scenario draws from every one of ``subpolicies.algos``)
    algos: tuple[str, ...] = ()
    role: str | None = None
    oracle: bool = False
    #: ``member_observation``: env (every member sees this env's observation) or own (its training env's)
    member_observation: str = "env"
    #: with ``scenarios.per_seed``: the config scenario this member set was made from (``similar`` for
    #: ``similar-s0``) and the sub-policy training seed whose checkpoints alone it chooses from; None otherwise
    family: str | None = None
    member_seed: int | None = None

    @property
    def paper_role(self) -> str:
        """The paper's scenario it stands for in the claims: its ``role``, else its rule."""
        return self.role or self.rule


#: the key of config ``scenarios`` that is a switch, not a scenario (workflow/schemas/config.schema.yaml)
PER_SEED = "per_seed"
#: the rules that choose checkpoints from a pool, so that one pool a training seed makes one member set
PER_SEED_RULES = ("similar", "differ")


def scenario_entries(scenarios: dict[str, Any]) -> dict[str, Any]:
    """Config ``scenarios`` without its ``per_seed`` switch: scenario name -> spec, in config order."""
    return {name: spec for name, spec in scenarios.items() if name != PER_SEED}


def per_seed(scenarios: dict[str, Any]) -> bool:
    """Config ``scenarios.per_seed`` (absent: False)."""
    return bool(scenarios.get(PER_SEED, False))


def member_set_name(scenario: str, seed: int) -> str:
    """The name of one training seed's member set of a scenario: ``similar``, 0 -> ``similar-s0``."""
    return f"{scenario}-s{int(seed)}"


def check_per_seed(scenarios: dict[str, Any], seeds: list[int] | tuple[int, ...]) -> None:
    """Raise :class:`ScenarioError` for a ``scenarios.per_seed`` that cannot be honoured, before any job: a value
    that is not a boolean, a ``fixed`` scenario (its members name their own seeds, so a training seed has no pool to
    choose from), or a member set name (``<scenario>-s<seed>``) that another scenario already has."""
    if PER_SEED not in scenarios:
        return
    value = scenarios[PER_SEED]
    if not isinstance(value, bool):
        raise ScenarioError(f"config scenarios.per_seed is {value!r} ({type(value).__name__}); accepted: true "
                            f"(one member set per sub-policy training seed) or false")
    if not value:
        return
    entries = scenario_entries(scenarios)
    fixed = [name for name, spec in entries.items() if spec.get("rule") not in PER_SEED_RULES]
    if fixed:
        raise ScenarioError(f"config scenarios.per_seed is true, but scenario(s) {fixed} have rule 'fixed', whose "
                            f"members name their own checkpoints and seeds: per_seed builds member sets by the "
                            f"rules {list(PER_SEED_RULES)} only; list one fixed scenario per member set instead, or "
                            f"set scenarios.per_seed to false")
    for name in entries:
        for seed in seeds:
            made = member_set_name(name, seed)
            if made in entries:
                raise ScenarioError(f"config scenarios.per_seed is true: scenario {name!r} at seed {seed} makes "
                                    f"member set {made!r}, which is also a configured scenario; rename that one")


def expand_per_seed(scenarios: dict[str, Scenario], seeds: tuple[int, ...]) -> dict[str, Scenario]:
    """One :class:`Scenario` per (scenario, training seed), seeds ascending within each scenario (as
    :func:`member_sets` lists them): ``similar`` with seeds (1, 0) -> ``similar-s0``, ``similar-s1``, each its
    rule and envs, ``family`` and ``member_seed`` set (the config's checks, :func:`check_per_seed`, have run)."""
    return {member_set_name(name, seed): replace(spec, name=member_set_name(name, seed), family=name,
                                                 member_seed=int(seed))
            for name, spec in scenarios.items() for seed in sorted(int(s) for s in seeds)}


def member_sets(scenarios: dict[str, Scenario]) -> dict[str, list[str]]:
    """Scenario family -> its member sets' names, in training-seed order, of typed scenarios (those with a
    ``family``: ``scenarios.per_seed``); {} when per_seed is off."""
    out: dict[str, list[tuple[int, str]]] = {}
    for name, spec in scenarios.items():
        if spec.family is not None and spec.member_seed is not None:
            out.setdefault(spec.family, []).append((spec.member_seed, name))
    return {family: [name for _, name in sorted(sets)] for family, sets in out.items()}


def _spaces(spec: EnvSpec, cache: dict[str, tuple]) -> tuple:
    """(observation space, action space) of one env of ``spec`` (made once per name)."""
    if spec.name not in cache:
        env = spec.make()
        try:
            cache[spec.name] = (env.observation_space, env.action_space)
        finally:
            env.close()
    return cache[spec.name]


def _describe(space: Any) -> str:
    """A space in one line: a Box by shape and dtype (its bounds can be long), anything else as gymnasium prints it."""
    shape, dtype = getattr(space, "shape", None), getattr(space, "dtype", None)
    return f"{type(space).__name__}(shape={shape}, dtype={dtype})" if hasattr(space, "low") else str(space)


def check_envs(scenarios: dict[str, Scenario], specs: dict[str, EnvSpec], subpolicy_envs: list[str],
               algos: list[str]) -> None:
    """Raise :class:`ScenarioError` for a scenario env or a member env the config cannot serve, before any job.

    A scenario's ``envs`` must be configured envs; a similar/differ scenario picks among sub-policies
    trained on its own env, so that env must train some (``subpolicies.envs``); a member from another
    env (``{env}:{algo}-{arch}/seed{seed}``) must name an env that trains sub-policies, whose
    observation and action spaces equal those of every env the scenario runs on (envs are made to read
    them); an ``oracle`` needs a fixed scenario.
    """
    unknown = [e for e in subpolicy_envs if e not in specs]
    if unknown:
        raise ScenarioError(f"config subpolicies.envs: {unknown} are not configured envs; envs: {sorted(specs)}")
    cache: dict[str, tuple] = {}
    for name, spec in scenarios.items():
        where = f"config scenarios.{name}"
        envs = list(spec.envs)
        unknown = [e for e in envs if e not in specs]
        if unknown:
            raise ScenarioError(f"{where}.envs: {unknown} are not configured envs; envs: {sorted(specs)}")
        if spec.rule in ("similar", "differ") and algos:
            bare = [e for e in envs if e not in subpolicy_envs]
            if bare:
                raise ScenarioError(f"{where}: rule {spec.rule!r} picks among sub-policies trained on its env, but "
                                    f"{bare} train none (subpolicies.envs: {subpolicy_envs}); use a fixed scenario "
                                    f"with '{{env}}:{{algo}}-{{arch}}/seed{{seed}}' members")
        if spec.oracle and spec.rule != "fixed":
            raise ScenarioError(f"{where}: oracle needs rule 'fixed' (members[i] is the skill of condition i), "
                                f"not {spec.rule!r}")
        for i, given in enumerate(spec.members):
            ref = parse_member(str(given), where=f"{where}.members[{i}]")
            if ref.env is None:
                continue
            if ref.env not in specs or ref.env not in subpolicy_envs:
                raise ScenarioError(f"{where}.members[{i}]: {given!r} names env {ref.env!r}, which trains no "
                                    f"sub-policies here; envs that do (subpolicies.envs): {subpolicy_envs}")
            trained_obs, trained_act = _spaces(specs[ref.env], cache)
            for env in envs:
                obs, act = _spaces(specs[env], cache)
                for what, theirs, ours in (("observation", trained_obs, obs), ("action", trained_act, act)):
                    if theirs != ours:
                        same_shape = _describe(theirs) == _describe(ours)
                        raise ScenarioError(
                            f"{where}.members[{i}]: {given!r} was trained on {ref.env}, whose {what} space "
                            f"{_describe(theirs)} differs from {env}'s {_describe(ours)}"
                            f"{' (in its bounds)' if same_shape else ''}, where the scenario's pickers run; a member "
                            f"must read and act in the picker's env (same spaces), e.g. both specs with the same "
                            f"indicator wrapper")


def check_algos(spec: dict[str, Any], algos: list[str], where: str) -> None:
    """Raise :class:`ScenarioError` for a scenario's own ``algos`` that cannot be drawn from: on a ``fixed`` scenario
    (whose members name their checkpoints), fewer than 2, one listed twice, or one ``subpolicies.algos`` does not
    train. ``algos``: config ``subpolicies.algos``; ``where``: ``config scenarios.<name>``."""
    given = list(spec["algos"])
    if spec["rule"] not in PER_SEED_RULES:
        raise ScenarioError(f"{where}.algos is {given}, but rule {spec['rule']!r} names its members (members:); algos "
                            f"is accepted by the rules {list(PER_SEED_RULES)}, which choose members among trained "
                            f"algos: remove it, or list the runs you mean as members")
    if len(given) < 2:
        raise ScenarioError(f"{where}.algos is {given}: a picker chooses among members, so a scenario needs at least "
                            f"2 algos; accepted: 2 or more of subpolicies.algos {algos}")
    repeated = sorted({a for a in given if given.count(a) > 1})
    if repeated:
        raise ScenarioError(f"{where}.algos is {given}, which lists {repeated} more than once; list each algo once "
                            f"(one member each), from subpolicies.algos {algos}")
    untrained = [a for a in given if a not in algos]
    if untrained:
        raise ScenarioError(f"{where}.algos is {given}, which names {untrained}, not trained by this config; "
                            f"accepted: 2 or more of subpolicies.algos {algos}")


def check_scenarios(scenarios: dict[str, dict[str, Any]], algos: list[str], external_names: list[str],
                    archs: list[str] | tuple[str, ...] = (), seeds: list[int] | tuple[int, ...] = ()) -> None:
    """Raise :class:`ScenarioError` for what the schema cannot see, before any job.

    Args:
        scenarios: config ``scenarios``.
        algos, archs, seeds: config ``subpolicies.algos``, ``subpolicies.archs``, ``seeds``: the trained runs
            a fixed scenario's ``{algo}-{arch}/seed{seed}`` member may name.
        external_names: names in config ``external.subpolicies``.

    Rejected: a differ scenario whose fractions do not match the algos it draws from (its own ``algos``, else
    ``subpolicies.algos``), a similar/differ scenario without algos, a scenario's own ``algos`` that
    :func:`check_algos` refuses, and a fixed scenario member that is not a reference
    (:func:`picker.scenarios.build.parse_member`), names an unconfigured external sub-policy or a run that is not
    trained (algo, arch or seed not configured), or repeats another member (same checkpoint reference, or same member name).
    Whether an ``@<step>`` checkpoint exists is only known once the run is trained: scenarios checks it.
    ``scenarios.per_seed`` is checked by :func:`check_per_seed`.
    """
    check_per_seed(scenarios, seeds)
    for name, spec in scenario_entries(scenarios).items():
        where = f"config scenarios.{name}"
        if spec["rule"] in ("similar", "differ") and not algos:
            raise ScenarioError(f"{where}: rule {spec['rule']!r} picks among trained algos, but subpolicies.algos is empty")
        if "algos" in spec:
            check_algos(spec, algos, where)
        if spec["rule"] == "differ":
            own = "algos" in spec  # the scenario's own algos, else every trained one
            drawn, key = (list(spec["algos"]), f"scenarios.{name}.algos") if own else (algos, "subpolicies.algos")
            if len(spec["fractions"]) != len(drawn) - 1:
                raise ScenarioError(f"{where}: fractions {spec['fractions']} must have len({key}) - 1 = "
                                    f"{len(drawn) - 1} entries (one per algo after the leading one"
                                    f"{f'; {key}: {drawn}' if own else ''})")
        if spec["rule"] == "fixed":
            refs = [parse_member(str(m), where=f"{where}.members[{i}]") for i, m in enumerate(spec["members"])]
            missing = [r.given for r in refs if r.source == "external" and r.given not in external_names]
            if missing:
                raise ScenarioError(f"{where}: members {missing} are not configured external sub-policies; "
                                    f"external.subpolicies names: {external_names} (a trained run is "
                                    f"'{{algo}}-{{arch}}/seed{{seed}}[@best|@final|@<step>]')")
            for i, ref in enumerate(refs):
                if ref.source != "trained":
                    continue
                for what, value, accepted, key in (("algo", ref.algo, list(algos), "subpolicies.algos"),
                                                   ("arch", ref.arch, list(archs), "subpolicies.archs"),
                                                   ("seed", ref.seed, [int(s) for s in seeds], "seeds")):
                    if value not in accepted:
                        raise ScenarioError(f"{where}.members[{i}]: {ref.given!r} names {what} {value!r}, which is "
                                            f"not trained by this config; {key}: {accepted}")
            by_key: dict[tuple, str] = {}
            by_name: dict[str, str] = {}
            for ref in refs:
                if by_key.setdefault(ref.key, ref.given) != ref.given:
                    raise ScenarioError(f"{where}: members {by_key[ref.key]!r} and {ref.given!r} name the same "
                                        f"checkpoint; list it once")
                if by_name.setdefault(ref.name, ref.given) != ref.given:
                    raise ScenarioError(f"{where}: members {by_name[ref.name]!r} and {ref.given!r} get the same member "
                                        f"name {ref.name!r} ('/' becomes '-'); rename the external sub-policy")
