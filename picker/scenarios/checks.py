"""Checks of config ``scenarios`` that the schema cannot make: members that exist, envs that fit.

They run once, when the config is loaded (:func:`picker.config.load_config`), so a bad scenario fails
before any job starts, naming the key, the value and what is accepted.
"""

from __future__ import annotations

from dataclasses import dataclass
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
    role: str | None = None
    oracle: bool = False
    #: ``member_observation``: env (every member sees this env's observation) or own (its training env's)
    member_observation: str = "env"

    @property
    def paper_role(self) -> str:
        """The paper's scenario it stands for in the claims: its ``role``, else its rule."""
        return self.role or self.rule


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


def check_scenarios(scenarios: dict[str, dict[str, Any]], algos: list[str], external_names: list[str],
                    archs: list[str] | tuple[str, ...] = (), seeds: list[int] | tuple[int, ...] = ()) -> None:
    """Raise :class:`ScenarioError` for what the schema cannot see, before any job.

    Args:
        scenarios: config ``scenarios``.
        algos, archs, seeds: config ``subpolicies.algos``, ``subpolicies.archs``, ``seeds``: the trained runs
            a fixed scenario's ``{algo}-{arch}/seed{seed}`` member may name.
        external_names: names in config ``external.subpolicies``.

    Rejected: a differ scenario whose fractions do not match the algos, a similar/differ scenario without
    algos, and a fixed scenario member that is not a reference (:func:`picker.scenarios.build.parse_member`),
    names an unconfigured external sub-policy or a run that is not trained (algo, arch or seed not
    configured), or repeats another member (same checkpoint reference, or same member name).
    Whether an ``@<step>`` checkpoint exists is only known once the run is trained: scenarios checks it.
    """
    for name, spec in scenarios.items():
        where = f"config scenarios.{name}"
        if spec["rule"] in ("similar", "differ") and not algos:
            raise ScenarioError(f"{where}: rule {spec['rule']!r} picks among trained algos, but subpolicies.algos is empty")
        if spec["rule"] == "differ" and len(spec["fractions"]) != len(algos) - 1:
            raise ScenarioError(f"{where}: fractions {spec['fractions']} must have len(subpolicies.algos) - 1 = "
                                f"{len(algos) - 1} entries (one per algo after the leading one)")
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
