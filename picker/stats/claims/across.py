"""Claims across tasks (claims_across_tasks.csv): each claim's per-task headline verdicts, counted over the tasks.

A config whose claims run on several envs (*tasks*, :attr:`picker.config.Config.task_envs`) has one headline row
per (claim, env, scenario, variant) in claims.csv, each decided at alpha by the exact sign test. Across tasks
three questions are asked of them, each with its multiplicity made explicit:

- **On every task** (of those that have the claim's scenario): supported only if every task's headline is
  supported. An intersection-union test (Berger 1982): each task at alpha gives level alpha for "on every task",
  no correction. Not supported if some task is not supported at alpha / T (Bonferroni over the T tasks).
- **On at least one task**: supported if some task is supported at alpha / T (Bonferroni: the sign test of
  each of its parts recomputed at alpha / T from the counts its rows carry, group-sequential over the audit's
  looks where the row's was; stopping a task's audit early only lowers the error, since the boundary holds
  however the looks stop). Not supported only if every task is not supported (intersection-union, each at alpha).
  A task frozen at its first decision at alpha rarely reaches alpha / T, so the sequential audit of T >= 2 tasks
  keeps it open while agreeing seeds could take it there (:func:`open_across`, :func:`picker.stats.audit.audit`).
- **k of T tasks**, each at alpha: a count, not a test of the family. Its expected number of wrong
  "supported" is at most T alpha (one alpha per task whose claim is false), which the row says.

A task whose scenario is absent (a config may run a scenario on some envs only) or not built (its members not
split by its rule, :mod:`picker.stats.scenario_checks`) is counted as *absent*: it is neither a failure nor one of
the T tasks tested, and the headline names the tasks where it was not built. A headline row whose exact counts cannot be read back (a
within-run headline: its counts may be a range from a published point's moments; a row with no data) is taken
as inconclusive at alpha / T, which can only lower the corrected verdicts' error. The counts are read back
from the rows (``measurement`` is the fraction of ``n`` runs beyond, per part) and checked: the sign test at
alpha on them must give the row's own verdict, or they are not used.

The error rates of the three at T = 2..4 tasks and n = 4..12 seeds, on the coverage suite's shapes:
tests/stats/test_across_tasks.py (``python tests/stats/test_across_tasks.py`` prints the table).

**Across member sets.** With ``scenarios.per_seed`` each sub-policy training seed builds its own member set of a
scenario (``similar-s0``, ``similar-s1``, ...: :mod:`picker.scenarios.checks`), and each set's claims are decided
in claims.csv as a scenario's are. A member set is a *stratum* as a task is, so the same three questions are asked
over the S member sets of one scenario family on one env (:func:`across_sets_table`, with :data:`SETS` where the
task table has :data:`TASKS`): "on every member set", "on at least one" (each at alpha / S) and k of S. The
verdicts are over the sets *built*, each judged on its own picker seeds; they say how far a verdict holds for
other members drawn the same way, not for every member set the training could make (S is small). As for tasks,
the sequential audit keeps a member set's claim decided at alpha open while agreeing seeds could take it to
alpha / S (:func:`open_across` over the family's sets; with tasks too, open while either question could gain:
:func:`picker.stats.audit.audit`). The error rates at S = 2..5: tests/stats/test_across_sets.py.

**Across tasks and member sets.** With T >= 2 tasks and member sets both, a family's sets nest within a task: set
``similar-s0`` of one task is built from that task's own checkpoints and has nothing to do with ``similar-s0`` of
another, so no stratum pairs them. :func:`across_tasks_sets_table` (claims_across_tasks_sets) asks the family's
questions over the N = sum of S_t (task, member set) pairs (:data:`TASK_SETS`), with :func:`nested`: "on every task,
on every member set" (intersection-union over the N pairs, each at alpha: level alpha; not supported if some pair
is not supported at alpha / N), "on at least one (task, member set)" (supported if some pair is at alpha / N,
Bonferroni over every pair; not supported only if every pair is at alpha), k of N pairs (at most N alpha wrongly
supported), and, per task, claims_across_sets' verdicts over its S_t sets, counted: "k of T tasks on which every
member set is supported", each task's intersection at alpha, at most T alpha tasks wrongly counted on average. A
task with no set of the family built (or with a headline) is absent and named. claims_across_tasks keeps its rows
of each member set across tasks (one per scenario of claims.csv, as the audit's "open at alpha / T across tasks"
names them) but labels them as pairing sets by training seed alone (``families``). The audit keeps a pair's
claim decided at alpha open while agreeing seeds could take it to alpha / N too (:func:`pair_of` places a headline
in its pair for both): kept open to alpha / T or alpha / S only, "on at least one (task, member set)" would
(almost) never be supported, even on a true claim. The error rates at T = 2, S = 2..3:
tests/stats/test_claims_across_nested.py.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import pandas as pd

from picker.stats.claims.verdicts import combine
from picker.stats.evidence import ACROSS
from picker.stats.intervals import SIGN, SIGN_SEQ
from picker.stats.settings import COLUMNS, Settings
from picker.stats.signtest import sign_verdict

VERDICTS = ("supported", "not supported", "inconclusive")


@dataclass(frozen=True)
class Stratum:
    """What the units of an across table are, in its words and columns: tasks (envs) or member sets.

    ``noun``: one unit ("task"); ``letter``: their number's symbol (T); ``column``: the suffix of the table's
    columns (``n_tasks``, ``every_task``, ...); ``absent``: why a unit without the claim's headline is absent."""

    noun: str
    letter: str
    column: str
    absent: str

    @property
    def plural(self) -> str:
        return f"{self.noun}s"

    @property
    def every(self) -> str:
        return f"on every {self.noun}"

    @property
    def any(self) -> str:
        return f"on at least one {self.noun}"

    @property
    def method(self) -> str:
        """The ``method`` of every row."""
        n, x = self.noun, self.letter
        return (f"{self.every}: intersection-union over the {self.plural} (each {n}'s headline at alpha; not "
                f"supported if some {n} is not supported at alpha / {x}, Bonferroni); "
                f"{self.any}: Bonferroni (each {n}'s sign test at alpha / {x}); "
                f"k of {x}: each {n} at alpha (a count)")

    def counted(self, t: int) -> str:
        """"3 tasks", "1 member set"."""
        return f"{t} {self.noun}{'s' if t != 1 else ''}"


#: the tasks of claims_across_tasks.csv: envs
TASKS = Stratum("task", "T", "task", "no such scenario, or not built: its members not split by its rule")
#: the member sets of one scenario family on one env (``scenarios.per_seed``)
SETS = Stratum("member set", "S", "set", "not built: its members not split by its rule, or no headline")

#: the (task, member set) pairs of claims_across_tasks_sets: each member set of a scenario family on each task
TASK_SETS = Stratum("(task, member set) pair", "N", "task_set",
                    "not built: its members not split by its rule, or no headline")

EVERY, ANY = TASKS.every, TASKS.any
METHOD = TASKS.method


def assumes(t: int, alpha: float, stratum: Stratum = TASKS) -> str:
    """What the three verdicts of a row over ``t`` strata (tasks, member sets) assume, in words (``assumes``)."""
    n, x = stratum.noun, stratum.letter
    corrected = f"alpha / {x} = {alpha / max(t, 1):.4g}"
    return (f"independent runs within each {n} (the sign test's assumption), no shape assumed; {stratum.plural} "
            f"need not be independent. {stratum.every}: each {n} at alpha = {alpha:g} gives level {alpha:g} for the "
            f"intersection, no correction needed, and not supported only if some {n} is not supported at "
            f"{corrected}; {stratum.any}: supported if some {n} is at {corrected}, "
            f"not supported only if every {n} is at alpha; k of {x} {stratum.plural}, each "
            f"at alpha: at most {x} alpha = {t * alpha:.4g} {stratum.plural} wrongly supported on average")


@lru_cache(maxsize=8192)
def _verdict(k: int, n: int, alpha: float, parts: int, looks: tuple[int, ...]) -> str:
    """:func:`picker.stats.signtest.sign_verdict`'s verdict, cached: a function of the counts alone."""
    return sign_verdict(k, n, alpha, parts, looks).verdict


@dataclass(frozen=True)
class TaskHeadline:
    """One task's headline of a claim: its verdict at alpha and, where the rows carry them, the exact counts
    (runs beyond, runs) of each of its parts and the looks its sign test was group-sequential over."""

    env: str
    verdict: str
    counts: tuple[tuple[int, int], ...] | None
    looks: tuple[int, ...] = ()

    def at(self, alpha: float) -> str:
        """The task's verdict with its sign test at ``alpha`` (parts: supported only if every part is, not
        supported if any is at alpha / parts); inconclusive without counts."""
        if not self.counts:
            return "inconclusive"
        parts = len(self.counts)
        return combine([_verdict(k, n, alpha, parts, self.looks) for k, n in self.counts])


def open_across(task: TaskHeadline, t: int, alpha: float) -> bool:
    """Whether the sequential audit keeps ``task``'s claim open for the question across ``t`` strata (tasks, or the
    member sets of a family: :class:`Stratum`): its headline is decided at ``alpha`` but not at ``alpha / t`` (what
    "on at least one" needs to be supported, and "on every" to be not supported), and agreeing seeds at a later
    planned look would decide it there (each part's runs all beyond for a supported headline, none beyond for a
    not-supported one). False for one stratum, a fixed design, an open headline (the audit's own rule pursues it)
    and a headline without counts."""
    if t < 2 or not task.counts or not task.looks or task.verdict == "inconclusive":
        return False
    target = alpha / t
    if task.at(target) == task.verdict:
        return False
    n0 = max(n for _, n in task.counts)
    for m in (m for m in task.looks if m > n0):
        more = m - n0
        counts = tuple((k + more if task.verdict == "supported" else k, n + more) for k, n in task.counts)
        if TaskHeadline(task.env, task.verdict, counts, task.looks).at(target) == task.verdict:
            return True
    return False


def headline_counts(head: Mapping[str, Any], parts: Sequence[Mapping[str, Any]], looks: tuple[int, ...],
                    alpha: float) -> tuple[tuple[tuple[int, int], ...] | None, tuple[int, ...]]:
    """((k, n) per part, looks) of a headline row and its ``role: part`` rows, or (None, ()) when the row carries
    no exact counts: it is not an across-runs sign-test row, a part's fraction times n is not a whole count, or the
    sign test at ``alpha`` on the counts does not give the row's verdict. ``looks``: the audit's planned looks,
    used when the row's method is the group-sequential sign test."""
    if head.get("level") != ACROSS or head.get("method") not in (SIGN.name, SIGN_SEQ.name):
        return None, ()
    schedule = tuple(looks) if head.get("method") == SIGN_SEQ.name else ()
    counts = []
    for row in (parts or [head]):
        n, fraction = row.get("n"), row.get("measurement")
        if n is None or fraction is None or not (math.isfinite(float(n)) and math.isfinite(float(fraction))):
            return None, ()
        n = int(n)
        k = round(float(fraction) * n)
        if n <= 0 or not 0 <= k <= n or abs(float(fraction) * n - k) > 1e-6:
            return None, ()
        counts.append((k, n))
    task = TaskHeadline("", str(head.get("verdict")), tuple(counts), schedule)
    if task.at(alpha) != task.verdict:
        return None, ()
    return task.counts, schedule


def task_headlines(claims: pd.DataFrame, s: Settings) -> dict[tuple[str, str, str], dict[str, TaskHeadline]]:
    """(claim, scenario, variant) -> env -> that task's headline (claims.csv's ``headline`` rows and their parts)."""
    return stratum_headlines(claims, s, lambda head: ((str(head["claim_id"]), str(head["scenario"]),
                                                       str(head["variant"])), str(head["env"])))


def stratum_headlines(claims: pd.DataFrame, s: Settings,
                      place: Callable[[Mapping[str, Any]], tuple[tuple[str, ...], str] | None]
                      ) -> dict[tuple[str, ...], dict[str, TaskHeadline]]:
    """group -> stratum -> that stratum's headline, of claims.csv's ``headline`` rows and their parts. ``place``
    maps a headline row to (its group key, its stratum's name), or None for a row of no group; the headline's
    ``env`` field holds the stratum's name (a task's env, a member set's scenario)."""
    alpha = 1 - s.confidence
    out: dict[tuple[str, ...], dict[str, TaskHeadline]] = {}
    if claims.empty:
        return out
    heads = claims[claims.headline.astype(bool)]
    part_rows = claims[claims.role == "part"]
    for head in heads.to_dict("records"):
        mine = part_rows[(part_rows.claim_id == head["claim_id"]) & (part_rows.env == head["env"])
                         & (part_rows.scenario == head["scenario"]) & (part_rows.variant == head["variant"])
                         & (part_rows.level == head["level"]) & (part_rows.quantity == head["quantity"])]
        where = place(head)
        if where is None:
            continue
        key, name = where
        counts, looks = headline_counts(head, mine.to_dict("records"), s.looks, alpha)
        out.setdefault(key, {})[name] = TaskHeadline(name, str(head["verdict"]), counts, looks)
    return out


@dataclass(frozen=True)
class Across:
    """A claim's verdicts across its T tasks (the tasks that have it)."""

    every: str
    any: str
    counts: dict[str, int]  # verdict at alpha -> tasks
    supported_corrected: int  # tasks supported at alpha / T


def across(tasks: Sequence[TaskHeadline], alpha: float) -> Across:
    """"On every task", "on at least one task" and the count of verdicts over ``tasks`` (each at ``alpha``)."""
    t = len(tasks)
    counts = {v: sum(1 for task in tasks if task.verdict == v) for v in VERDICTS}
    corrected = [task.at(alpha / t) for task in tasks] if t else []
    if t and counts["supported"] == t:
        every = "supported"
    elif "not supported" in corrected:
        every = "not supported"
    else:
        every = "inconclusive"
    if "supported" in corrected:
        anyone = "supported"
    elif t and counts["not supported"] == t:
        anyone = "not supported"
    else:
        anyone = "inconclusive"
    return Across(every, anyone, counts, corrected.count("supported"))


def headline(cid: str, scenario: str, variant: str, result: Across, absent: int, unbuilt: int = 0,
             stratum: Stratum = TASKS, where: str = "") -> str:
    """"C3 differ/paper: supported on 3 of 4 tasks, not supported on 1" (and inconclusive on, not built on,
    absent on); ``where`` follows the label ("C3 differ/paper on Ant: supported on 2 of 3 member sets")."""
    t = sum(result.counts.values())
    label = f"{cid} {scenario}/{variant}{f' on {where}' if where else ''}"
    words = f"{label}: supported on {result.counts['supported']} of {stratum.counted(t)}"
    for verdict in ("not supported", "inconclusive"):
        if result.counts[verdict]:
            words += f", {verdict} on {result.counts[verdict]}"
    if unbuilt:
        words += f"; not built on {unbuilt} (the rule could not split its members there)"
    if absent - unbuilt:
        words += f"; absent on {absent - unbuilt} (no {scenario} {'scenario there' if stratum is TASKS else 'headline'})"
    return words


def _stratum_row(present: Sequence[TaskHeadline], absent: Sequence[str], unbuilt: Mapping[str, str], alpha: float,
                 stratum: Stratum, what: str, configured: int) -> tuple[dict[str, Any], Across]:
    """(the across columns of one row, its verdicts) over ``present`` strata (their headlines) and ``absent`` ones
    (``unbuilt``: absent stratum -> why it is not built); ``what``: the phrase the detail names the strata by ("the
    similar scenario built")."""
    t, x = len(present), stratum.letter
    result = across(present, alpha)
    listing = [f"{task.env}: {task.verdict}" for task in present] + [
        f"{name}: not built ({unbuilt[name]})" if name in unbuilt else f"{name}: absent" for name in absent]
    uncounted = [task.env for task in present if task.counts is None]
    detail = (f"{x} = {t} {stratum.noun}(s) with {what}, of {configured} configured; absent {stratum.plural} "
              f"({stratum.absent}) are not tested and not counted as failures")
    if uncounted:
        detail += (f"; no exact sign-test counts in the headline rows of {', '.join(uncounted)} (a within-run "
                   f"or undecidable headline): taken as inconclusive at alpha / {x}")
    c = stratum.column
    return {f"n_{c}s": t, "supported": result.counts["supported"], "not_supported": result.counts["not supported"],
            "inconclusive": result.counts["inconclusive"], "absent": len(absent), f"{c}s": "; ".join(listing),
            f"every_{c}": result.every, f"at_least_one_{c}": result.any,
            "supported_corrected": result.supported_corrected, "alpha": alpha, "false_supports_bound": t * alpha,
            "method": stratum.method, "assumes": assumes(t, alpha, stratum), "detail": detail}, result


def _claim_words(claims: pd.DataFrame) -> tuple[dict, dict]:
    """(claim id -> its words, (claim id, scenario, variant) -> the headline's question), from claims.csv."""
    words = claims.drop_duplicates("claim_id").set_index("claim_id")["claim"].to_dict()
    questions = (claims[claims.headline.astype(bool)].drop_duplicates(["claim_id", "scenario", "variant"])
                 .set_index(["claim_id", "scenario", "variant"])["question"].to_dict())
    return words, questions


def _paired_by_seed(scenario: str, family: str) -> tuple[str, str]:
    """(the headline's, the detail's) label of a claims_across_tasks row over one member set of ``family`` on each
    task: the sets are paired by training seed alone, no stratum (claims_across_tasks_sets has the family's)."""
    return (f"; member set {scenario} of each task, paired by training seed only: not one stratum (the {family} "
            f"family across tasks and sets: claims_across_tasks_sets)",
            f"; {scenario} is one member set of the {family} family on each task, each built from that task's own "
            f"checkpoints: pairing the tasks' sets by training seed makes no stratum, so these verdicts are those "
            f"of an arbitrary pairing; the {family} family's verdicts over tasks and member sets are "
            f"claims_across_tasks_sets.csv's")


def across_tasks_table(claims: pd.DataFrame, s: Settings, tasks: Sequence[str] | None = None,
                       unbuilt: Mapping[tuple[str, str], str] | None = None,
                       families: Mapping[str, Sequence[str]] | None = None) -> pd.DataFrame:
    """claims_across_tasks.csv: one row per (claim, scenario, variant) over ``tasks`` (the config's task envs;
    default: the envs of claims.csv's headlines). Header only below 2 tasks: one task has no across.
    ``unbuilt``: (env, scenario) -> why that scenario is not built (:mod:`picker.stats.scenario_checks`); such a
    task has no claim rows, so it is absent, and is named as not built. ``families`` (``scenarios.per_seed``:
    :attr:`picker.config.Config.member_sets`): a member set's row is kept, its verdicts as any scenario's, but its
    headline and detail say that it pairs the tasks' sets by training seed only, not one stratum
    (:func:`_paired_by_seed`; the nested question is :func:`across_tasks_sets_table`'s). Without: as before."""
    unbuilt = dict(unbuilt or {})
    family_of = {name: family for family, names in (families or {}).items() for name in names}
    columns = COLUMNS["claims_across_tasks"]
    heads = task_headlines(claims, s)
    envs = list(tasks) if tasks is not None else sorted({env for by_env in heads.values() for env in by_env})
    if len(envs) < 2 or not heads:
        return pd.DataFrame(columns=columns)
    alpha = 1 - s.confidence
    words, questions = _claim_words(claims)
    rows = []
    for (cid, scenario, variant), by_env in sorted(heads.items()):
        present = [by_env[env] for env in envs if env in by_env] + [by_env[e] for e in sorted(set(by_env) - set(envs))]
        absent = [env for env in envs if env not in by_env]
        why = {env: unbuilt[(env, scenario)] for env in absent if (env, scenario) in unbuilt}
        cells, result = _stratum_row(present, absent, why, alpha, TASKS, f"the {scenario} scenario built", len(envs))
        said = headline(cid, scenario, variant, result, len(absent), len(why))
        if scenario in family_of:
            label, note = _paired_by_seed(scenario, family_of[scenario])
            said, cells["detail"] = said + label, cells["detail"] + note
        rows.append({"claim_id": cid, "claim": words.get(cid, ""), "scenario": scenario, "variant": variant,
                     "question": questions.get((cid, scenario, variant), ""), **cells, "headline": said})
    return pd.DataFrame(rows, columns=columns)


#: the columns of claims_across_sets (:func:`across_sets_table`): claims_across_tasks's, per env, over member sets
SET_COLUMNS = COLUMNS["claims_across_sets"]


def across_sets_table(claims: pd.DataFrame, s: Settings, families: Mapping[str, Sequence[str]],
                      unbuilt: Mapping[tuple[str, str], str] | None = None) -> pd.DataFrame:
    """claims_across_sets: one row per (claim, env, scenario family, variant) over the family's member sets, the
    across-task questions with member sets as the strata (:data:`SETS`).

    ``families``: scenario family -> its member sets' scenario names, in training-seed order (``{"similar":
    ["similar-s0", "similar-s1"]}``: :attr:`picker.config.Config.member_sets`); claims.csv's rows of a member set are
    its scenario's. ``unbuilt``: (env, member set) -> why it is not built (:mod:`picker.stats.scenario_checks`):
    absent, and named so. A family whose sets have no headline on an env has no row there; a family of one set
    has its row (S = 1: the three verdicts are that set's). Columns: :data:`SET_COLUMNS`, as claims_across_tasks
    with ``env`` added and ``task`` read as ``set``."""
    unbuilt = dict(unbuilt or {})
    family_of = {name: family for family, names in families.items() for name in names}
    heads = stratum_headlines(claims, s, lambda head: (
        ((str(head["claim_id"]), str(head["env"]), family_of[str(head["scenario"])], str(head["variant"])),
         str(head["scenario"])) if str(head["scenario"]) in family_of else None))
    if not heads:
        return pd.DataFrame(columns=SET_COLUMNS)
    alpha = 1 - s.confidence
    words, questions = _claim_words(claims)
    rows = []
    for (cid, env, family, variant), by_set in sorted(heads.items()):
        names = list(families[family])
        present = [by_set[name] for name in names if name in by_set]
        absent = [name for name in names if name not in by_set]
        why = {name: unbuilt[(env, name)] for name in absent if (env, name) in unbuilt}
        cells, result = _stratum_row(present, absent, why, alpha, SETS, f"a headline of the {family} scenario on {env}",
                                     len(names))
        rows.append({"claim_id": cid, "claim": words.get(cid, ""), "env": env, "scenario": family, "variant": variant,
                     "question": questions.get((cid, present[0].env, variant), ""), **cells,
                     "headline": headline(cid, family, variant, result, len(absent), len(why), SETS, env)})
    return pd.DataFrame(rows, columns=SET_COLUMNS)



@dataclass(frozen=True)
class Nested:
    """A claim's verdicts over T tasks x S_t member sets: ``pairs`` over every (task, member set) pair (N = the sum
    of S_t, :data:`TASK_SETS`), ``tasks`` per task over its member sets (claims_across_sets' verdicts, :data:`SETS`)."""

    pairs: Across
    tasks: dict[str, Across]

    @property
    def every_set_tasks(self) -> int:
        """k of T: the tasks on which every member set is supported (each task's intersection at alpha)."""
        return sum(1 for result in self.tasks.values() if result.every == "supported")


def nested(by_task: Mapping[str, Sequence[TaskHeadline]], alpha: float) -> Nested:
    """The verdicts over ``by_task`` (task -> its member sets' headlines; a task without one is absent, left out):
    :func:`across` over every (task, member set) pair (on every pair: intersection-union, each at alpha; on at least
    one: Bonferroni, each at alpha / N) and over each task's own sets (each at alpha / S_t)."""
    present = {task: list(heads) for task, heads in by_task.items() if heads}
    return Nested(across([head for heads in present.values() for head in heads], alpha),
                  {task: across(heads, alpha) for task, heads in present.items()})


def pair_of(family_of: Mapping[str, str], envs: Collection[str] | None = None
            ) -> Callable[[Mapping[str, Any]], tuple[tuple[str, str, str], str] | None]:
    """The place of a headline row among the (task, member set) pairs, for :func:`stratum_headlines`: its group
    (claim id, scenario family, variant) and its pair ``"env/member set"``; None for a row of no family in
    ``family_of`` (member set -> its family) or, given ``envs``, of another env. The nested table and the audit's
    keep-open rule (:func:`picker.stats.audit.audit`) place pairs by it alike."""
    def place(head: Mapping[str, Any]) -> tuple[tuple[str, str, str], str] | None:
        env, scenario = str(head["env"]), str(head["scenario"])
        if scenario not in family_of or (envs is not None and env not in envs):
            return None
        return (str(head["claim_id"]), family_of[scenario], str(head["variant"])), f"{env}/{scenario}"
    return place


def across_tasks_sets_table(claims: pd.DataFrame, s: Settings, tasks: Sequence[str],
                            families: Mapping[str, Sequence[str]],
                            unbuilt: Mapping[tuple[str, str], str] | None = None) -> pd.DataFrame:
    """claims_across_tasks_sets: one row per (claim, scenario family, variant) over the T ``tasks`` (the config's
    task envs) x the family's S_t member sets on each (``families``, as :func:`across_sets_table`'s), the member sets
    nested within a task (:func:`nested`). Its three questions are over the N (task, member set) pairs with a
    headline (:data:`TASK_SETS`: ``n_task_sets``, ``task_sets``, ``every_task_set``, ``at_least_one_task_set``,
    ``supported_corrected`` at alpha / N, ``false_supports_bound`` N alpha); ``per_task`` gives each task's verdicts
    over its own sets (claims_across_sets'), ``every_set_tasks`` counts the tasks on which every set is supported
    (k of T, each at alpha: ``every_set_tasks_bound`` T alpha). ``unbuilt``: (env, member set) -> why it is not
    built: that pair is absent and named; a task with no pair present is absent (``absent_tasks``) and named.
    Header only below 2 tasks or without member sets: claims_across_tasks and claims_across_sets ask all there is."""
    unbuilt = dict(unbuilt or {})
    columns = COLUMNS["claims_across_tasks_sets"]
    family_of = {name: family for family, names in families.items() for name in names}
    if len(tasks) < 2 or not family_of:
        return pd.DataFrame(columns=columns)
    heads = stratum_headlines(claims, s, pair_of(family_of))
    if not heads:
        return pd.DataFrame(columns=columns)
    headed = claims[claims.headline.astype(bool) & claims.scenario.astype(str).isin(family_of)]
    envs = list(tasks) + sorted(set(headed.env.astype(str)) - set(tasks))
    alpha = 1 - s.confidence
    words, questions = _claim_words(claims)
    rows = []
    for (cid, family, variant), by_pair in sorted(heads.items()):
        names = list(families[family])
        by_task = {env: [by_pair[f"{env}/{name}"] for name in names if f"{env}/{name}" in by_pair] for env in envs}
        present = [head for env in envs for head in by_task[env]]
        absent = [f"{env}/{name}" for env in envs for name in names if f"{env}/{name}" not in by_pair]
        why = {f"{env}/{name}": unbuilt[(env, name)] for env in envs for name in names
               if f"{env}/{name}" not in by_pair and (env, name) in unbuilt}
        cells, result = _stratum_row(present, absent, why, alpha, TASK_SETS, f"a headline of the {family} scenario",
                                     len(envs) * len(names))
        nest = nested(by_task, alpha)
        t, gone = len(nest.tasks), [env for env in envs if env not in nest.tasks]
        per_task = [f"{env} ({SETS.counted(sum(r.counts.values()))}): every {r.every}, at least one {r.any}"
                    for env, r in nest.tasks.items()] + [f"{env}: absent (no {family} set with a headline)"
                                                         for env in gone]
        said = (headline(cid, family, variant, result, len(absent), len(why), TASK_SETS)
                + f"; every member set supported on {nest.every_set_tasks} of {TASKS.counted(t)}"
                + (f"; absent tasks: {', '.join(gone)}" if gone else ""))
        rows.append({
            "claim_id": cid, "claim": words.get(cid, ""), "scenario": family, "variant": variant,
            "question": questions.get((cid, present[0].env.rsplit("/", 1)[1], variant), ""), **cells,
            "n_tasks": t, "absent_tasks": len(gone), "per_task": "; ".join(per_task), "headline": said,
            "every_set_tasks": nest.every_set_tasks, "every_set_tasks_bound": t * alpha,
            "method": (f"{TASK_SETS.method}; per task: on every member set, on at least one (claims_across_sets, "
                       f"each set at alpha, alpha / S_t); k of T tasks on which every member set is supported: each "
                       f"task's intersection at alpha (a count)"),
            "assumes": (f"{cells['assumes']}; k of T = {t} tasks on which every member set is supported, each at "
                        f"level {alpha:g}: at most T alpha = {t * alpha:.4g} tasks wrongly counted on average. The "
                        f"member sets are nested within a task: a task's sets share its env, those of different "
                        f"tasks are built apart and paired by nothing"),
            "detail": (f"{cells['detail']}; T = {TASKS.counted(t)} with a headline on a {family} set, of "
                       f"{len(envs)} configured" + (f"; absent: {', '.join(gone)}" if gone else ""))})
    return pd.DataFrame(rows, columns=columns)
