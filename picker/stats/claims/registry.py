"""The paper's claims, one entry each: its words and what it asks of one picker configuration.

An entry is a function of a :class:`Configuration` that yields what the claim asks there (nothing where it does
not apply): :class:`Returns` for a claim on returns (its question, bound, parts, and the runs it uses; each part's
values paired by :func:`.values.paired_values`), :class:`Shares` for a claim on selection shares. One loop
(:func:`.table.claims_table`) evaluates every entry of :data:`REGISTRY` on every configuration, in its order, so a
new claim is one new entry::

    @claim("C9", "The picker's return is positive")
    def positive(x: Configuration) -> Iterator[Ask]:
        yield Returns(question="most runs return more than 0, at every term", bound=Bound("above", low=0.0),
                      parts=[(f"k{t}", paired_values([x.by_term[t]])) for t in x.terms], uses=x.runs(x.terms),
                      detail=f"picker's return; terms {x.terms}; above 0")
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pandas as pd

from picker.stats.claims.rising import rising_note
from picker.stats.claims.rows import Rows, return_rows, score_quantity, share_rows
from picker.stats.claims.values import Values, paired_values
from picker.stats.claims.verdicts import Bound
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.references import best_member, scenario_rewards
from picker.stats.settings import Settings


@dataclass
class Configuration:
    """One picker configuration (env, scenario, variant) and what its claims are asked of, each computed once."""

    c: Collection
    s: Settings
    key: tuple[str, str, str]
    #: term -> this configuration's runs (one a seed) at that term
    by_term: dict[int, list[Run]]
    #: the paper's scenario it stands for (differ, similar, switching, synergy, ...): :func:`paper_rule`
    rule: str
    #: per_seed_shares of every picker's selections (:func:`picker.stats.summaries.per_seed_shares`)
    shares: pd.DataFrame
    #: every picker configuration: (env, scenario, variant) -> term -> runs (C7 compares two of them)
    pickers: dict[tuple[str, str, str], dict[int, list[Run]]] = field(default_factory=dict)
    #: config ``picker.variants``: name -> {update, observe}
    variants: dict[str, dict[str, str]] | None = None

    @property
    def env(self) -> str:
        return self.key[0]

    @property
    def scenario(self) -> str:
        return self.key[1]

    @property
    def variant(self) -> str:
        return self.key[2]

    @property
    def terms(self) -> list[int]:
        return sorted(self.by_term)

    def runs(self, terms: Iterable[int]) -> list[Run]:
        """This configuration's runs at ``terms``, term by term."""
        return [r for t in terms for r in self.by_term[t]]

    @property
    def mid_terms(self) -> list[int]:
        """The terms in ``stats.claims.synergy_terms`` (a closed range)."""
        low, high = self.s.synergy_terms
        return [t for t in self.terms if low <= t <= high]

    @property
    def long_terms(self) -> list[int]:
        """The terms above ``stats.claims.long_term``."""
        return [t for t in self.terms if t > self.s.long_term]

    @cached_property
    def rewards(self) -> dict[str, float]:
        """member -> its scenario reward (:func:`picker.stats.references.scenario_rewards`)."""
        return scenario_rewards(self.c, self.env, self.scenario)

    @cached_property
    def member_runs(self) -> dict[str, list[Run]]:
        """member -> its member-alone baseline runs with a final evaluation."""
        out: dict[str, list[Run]] = {}
        for run in self.c.runs:
            if (run.kind == "member" and run.env == self.env and run.scenario == self.scenario
                    and run.final_returns is not None):
                out.setdefault(run.member, []).append(run)
        return out

    @cached_property
    def oracle_runs(self) -> list[Run]:
        """The oracle baseline's runs (it picks by the condition) with a final evaluation."""
        return [r for r in self.c.runs if r.kind == "oracle" and r.env == self.env and r.scenario == self.scenario
                and r.final_returns is not None]

    @cached_property
    def quantity(self) -> str:
        """What a return claim measures here: final return, or the last curve point's where a run has no final."""
        return score_quantity(self.runs(self.terms))

    @cached_property
    def rising(self) -> str:
        """"train longer (...)" when some term's curve still rises (:func:`.rising.rising_note`), else ""."""
        return rising_note(self.by_term, self.terms, self.s.confidence)


def paper_rule(c: Collection, env: str, scenario: str, scenario_rules: dict[str, str]) -> str:
    """The paper's scenario (differ, similar) that ``scenario`` stands for: the rule that built it, or for a
    ``fixed`` scenario the role the config gives it (``scenario_rules``)."""
    record = c.scenarios.get(env, {}).get(scenario) or {}
    rule = str(record.get("rule") or "")
    if rule in ("", "fixed"):
        return str(scenario_rules.get(scenario) or rule or scenario)
    return rule


@dataclass(frozen=True)
class Returns:
    """A claim on returns at one configuration: rows at both levels, the mean (an estimate) and the typical run
    (the sign test on whether most runs' values are beyond ``bound``, at every part).

    ``parts``: (label, values) per part, each already paired; ``uses``: the runs (configurations) the claim is
    computed from, what one more seed of it costs; ``missing``: what the rows say when there are no parts."""

    question: str
    bound: Bound
    parts: list[tuple[str, Values]]
    uses: list[Run]
    detail: str
    missing: str = ""

    def add_rows(self, rows: Rows, cid: str, x: Configuration) -> None:
        return_rows(rows, cid, x.key, x.quantity, self.parts, self.bound, rising=x.rising, question=self.question,
                    detail=self.detail, missing=self.missing)


@dataclass(frozen=True)
class Shares:
    """A claim on selection shares at one term: ``member``'s share (None: each run's most-picked member's) beyond
    ``bound``, on the greedy final evaluation and on training (:func:`.rows.share_rows`). ``uses``: the runs at
    ``term``; ``what``: added to the rows' detail."""

    term: int
    member: str | None
    bound: Bound
    uses: list[Run]
    what: str

    def add_rows(self, rows: Rows, cid: str, x: Configuration) -> None:
        share_rows(rows, cid, x.key, self.term, self.uses, x.shares, self.member, self.bound, self.what)


Ask = Returns | Shares


@dataclass(frozen=True)
class Claim:
    """One claim: ``id`` (claims.csv ``claim_id``), ``words`` (``claim``, the paper's) and ``ask``, what it asks of a
    configuration (nothing where it does not apply)."""

    id: str
    words: str
    ask: Callable[[Configuration], Iterable[Ask]]


#: claim id -> claim, in the order claims.csv lists them
REGISTRY: dict[str, Claim] = {}


def claim(cid: str, words: str, registry: dict[str, Claim] = REGISTRY) -> Callable:
    """Register the decorated function as claim ``cid``'s ``ask`` in ``registry`` (the shipped one by default)."""
    def register(ask: Callable[[Configuration], Iterable[Ask]]) -> Callable[[Configuration], Iterable[Ask]]:
        if cid in registry:
            raise ValueError(f"claim {cid!r} is registered twice (first: {registry[cid].ask.__name__})")
        registry[cid] = Claim(cid, words, ask)
        return ask
    return register


def _beats_each_member(x: Configuration) -> list[tuple[str, Values]]:
    """The picker minus each member alone, paired by seed and episode, at every term."""
    return [(f"k{t} - {member}", paired_values([x.by_term[t]], [runs])) for t in x.terms
            for member, runs in sorted(x.member_runs.items())]


@claim("C1", "The picker's return is within +-20% of its sub-policies' returns")
def near_its_members(x: Configuration) -> Iterator[Ask]:
    """1 + (picker - base) / |base| within [1 - within, 1 + within] at every term, base the members' average reward."""
    if not x.rewards:
        return
    s = x.s
    base = float(np.mean(list(x.rewards.values())))
    yield Returns(
        question=f"most runs within +-{s.within:.0%} of the sub-policies' average reward, at every term",
        bound=Bound("within", 1 - s.within, 1 + s.within),
        parts=[(f"k{t}", paired_values([x.by_term[t]], ref=base, shift=1.0, scale=1 / abs(base))) for t in x.terms],
        uses=x.runs(x.terms),
        detail=f"1 + (picker - base) / |base|, base = sub-policies' average reward {base:.1f}; bounds "
               f"[{1 - s.within:g}, {1 + s.within:g}]; terms {x.terms}")


@claim("C2", "With picking term 1 the picker picks its sub-policies nearly evenly")
def even_at_term_one(x: Configuration) -> Iterator[Ask]:
    """At term 1, each run's largest share at most 1/M + even_tolerance (M members)."""
    if 1 not in x.by_term:
        return
    shares = x.shares
    n_members = len(x.rewards) or int(shares[(shares.env == x.env) & (shares.scenario == x.scenario)].member.nunique()
                                      if not shares.empty else 0)
    if n_members:
        yield Shares(1, None, Bound("below", high=1 / n_members + x.s.even_tolerance), x.by_term[1],
                     f"; nearly even means at most 1/{n_members} + {x.s.even_tolerance:g}")


@claim("C3", "With picking term 6 the picker picks the best sub-policy more than 90% of the time when sub-policies "
             "differ")
def best_member_at_term_six(x: Configuration) -> Iterator[Ask]:
    """On a differ scenario at term 6, the share of the best member (by scenario reward) above greedy_share."""
    if x.rule == "differ" and 6 in x.by_term and x.rewards:
        best = max(x.rewards, key=x.rewards.get)
        yield Shares(6, best, Bound("above", low=x.s.greedy_share), x.by_term[6],
                     f" (the best member, scenario reward {x.rewards[best]:.1f})")


@claim("C4", "With picking terms 3 to 9 the picker beats the best sub-policy when sub-policies are similar")
def beats_best_member(x: Configuration) -> Iterator[Ask]:
    """On a similar scenario, every term in synergy_terms: the picker minus the best member baseline of the same
    seed, on the same episodes, above 0; minus the best member's scenario reward (a constant) without baselines."""
    terms = x.mid_terms
    if not (x.rule == "similar" and terms):
        return
    name, _ = best_member(x.c, x.env, x.scenario)
    ref = max(x.rewards.values()) if x.rewards else None
    if not name and ref is None:
        return
    against = (f"the best member baseline {name} of the same seed, on the same episodes (paired)" if name
               else f"the best scenario member's reward {ref:.1f} (a constant)")
    yield Returns(
        question=f"most runs beat {name or 'the best member'} on the same episodes, at every term "
                 f"{terms[0]}-{terms[-1]}",
        bound=Bound("above", low=0.0),
        parts=[(f"k{t}", paired_values([x.by_term[t]], [x.member_runs[name]]) if name
                else paired_values([x.by_term[t]], ref=float(ref))) for t in terms],
        uses=x.runs(terms) + (x.member_runs.get(name, []) if name else []),
        detail=f"picker minus {against}; terms {terms}; above 0")


@claim("C5", "A picking term that is too long (> 10 steps) hurts the picker's return")
def long_terms_hurt(x: Configuration) -> Iterator[Ask]:
    """Per seed, the mean return of its runs at terms above long_term minus that of its runs in synergy_terms,
    below 0 (one seed's runs share their final-evaluation episodes)."""
    long, mid = x.long_terms, x.mid_terms
    if not (long and mid):
        return
    yield Returns(
        question=f"in most seeds the terms {long} do worse than the terms {mid}",
        bound=Bound("below", high=0.0),
        parts=[("long - mid", paired_values([x.by_term[t] for t in long], [x.by_term[t] for t in mid]))],
        uses=x.runs(long + mid),
        detail=f"per seed, mean return of its runs with terms {long} minus its runs with terms {mid} (the same "
               f"seed's runs share their final-evaluation episodes: paired); below 0")


@claim("C6", "When the right sub-policy changes within an episode (the switching task), the picker beats every "
             "sub-policy alone and reaches at least 80% of the oracle that picks by the condition")
def beats_members_near_oracle(x: Configuration) -> Iterator[Ask]:
    """On a switching scenario, every term: the picker minus each member alone, and minus oracle_share x the
    oracle, each of the same seed on the same episodes, above 0. Without the oracle, half the claim is
    unmeasured: no parts, inconclusive."""
    if x.rule != "switching":
        return
    s = x.s
    parts = []
    if x.oracle_runs:
        parts = _beats_each_member(x) + [
            (f"k{t} - {s.oracle_share:g} oracle", paired_values([x.by_term[t]], [x.oracle_runs], b_scale=s.oracle_share))
            for t in x.terms]
    yield Returns(
        question=f"most runs beat every member alone and reach {s.oracle_share:.0%} of the oracle, at every term",
        bound=Bound("above", low=0.0),
        parts=parts,
        uses=x.runs(x.terms) + [r for v in x.member_runs.values() for r in v] + x.oracle_runs,
        detail=f"picker minus each member alone and picker minus {s.oracle_share:g} x the oracle, each of the same "
               f"seed on the same episodes (paired); terms {x.terms}; above 0",
        missing="no oracle baseline: set oracle: true on the scenario")


@claim("C7", "On the switching task a picker that cannot see the current observation (observe: reset) does worse "
             "than one that can")
def seeing_beats_blind(x: Configuration) -> Iterator[Ask]:
    """On a switching scenario, for an observe-reset variant: each twin variant of the same update that observes
    the current observation, minus this one, same seed and episodes, above 0 at every term both ran."""
    variants = x.variants
    if not (x.rule == "switching" and variants and x.variant in variants
            and variants[x.variant]["observe"] == "reset"):
        return
    update = variants[x.variant]["update"]
    twins = [v for v, spec in variants.items() if spec["observe"] == "current" and spec["update"] == update
             and (x.env, x.scenario, v) in x.pickers]
    for twin in twins:
        current = x.pickers[(x.env, x.scenario, twin)]
        yield Returns(
            question=f"in most seeds {twin} (observe: current) beats {x.variant} (observe: reset), at every term",
            bound=Bound("above", low=0.0),
            parts=[(f"k{t}: {twin} - {x.variant}", paired_values([current[t]], [x.by_term[t]]))
                   for t in x.terms if t in current],
            uses=[r for t in x.terms for r in x.by_term[t] + current.get(t, [])],
            detail=f"variant {twin} (observe: current) minus {x.variant} (observe: reset), same update {update!r}, "
                   f"same seed and episodes (paired); terms {x.terms}; above 0")


@claim("C8", "Skills that are each incomplete (a front-lame and a hind-lame ant) together beat each alone on the "
             "healthy ant")
def together_beat_each_alone(x: Configuration) -> Iterator[Ask]:
    """On a synergy scenario, every term: the picker minus each member alone, same seed and episodes, above 0."""
    if x.rule != "synergy":
        return
    yield Returns(
        question="most runs beat each member alone on the same episodes, at every term",
        bound=Bound("above", low=0.0),
        parts=_beats_each_member(x),
        uses=x.runs(x.terms) + [r for v in x.member_runs.values() for r in v],
        detail=f"picker minus each member alone, same seed and episodes (paired); terms {x.terms}; above 0",
        missing="no member baselines")


#: claim id -> the paper's claim in words
CLAIMS: dict[str, str] = {cid: c.words for cid, c in REGISTRY.items()}
