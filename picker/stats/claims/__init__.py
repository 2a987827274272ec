"""The paper's claims, each asked as what most runs do and decided by an exact method (claims.csv).

The paper reports one run per configuration, and each claim says what *a run* does. Several seeds answer
whether **most runs do it**: the headline row of every claim (``role`` typical, ``question`` in words, e.g.
"most runs beat ppo-mlp on the same episodes, at every term") counts the runs strictly beyond the claim's
bound and asks whether that fraction is above one half, by the exact sign test (:mod:`picker.stats.signtest`).
That holds for every distribution at every n: a minority of collapsed seeds, a long tail or ties change the
fraction, never the test's error rate. ``supported`` if the count of runs beyond reaches the boundary, ``not
supported`` if the count of runs not beyond does, else ``inconclusive``; each way one-sided at alpha = 1 -
confidence (at most one verdict can be wrong for any truth). In a sequential audit the boundary is
group-sequential over the planned looks. A claim over several parts (terms, members) is supported only if every
part is (an intersection-union test) and not supported if any part is at alpha / parts (Bonferroni, Holm's
first step).

Comparisons are paired where the design pairs them: a picker of run seed s and its baselines of seed s share
their final-evaluation episodes, so C4, C6 and C8 take per seed the picker's score minus the member's, C7 the
twin variant's minus this one's, and C5 per seed the mean of its long-term runs minus the mean of its
synergy-range runs. Within run the same differences are taken episode by episode.

The mean stays beside the headline as the estimate (column ``mean``) and on rows of its own (``role`` claim):
a selection share's mean gets the betting interval (valid at every n for any distribution on [0, 1]; episodes
pooled over several runs, whose means differ, Hoeffding's); a return's mean gets none (``NO_MEAN``): returns are
unbounded, and no interval of their mean covers as it promises on every shape picker seeds take (the
calibrated t interval fails when a minority of seeds collapse: tests/stats/test_coverage.py), so no verdict
rests on a mean of returns.

Levels (:mod:`picker.stats.evidence`): *across runs* (one value per seed) and *within run* (the episodes of the
final evaluations: one run's take the same sign test, several runs' pooled take Hoeffding's interval on the
fraction beyond; a published curve point known only by its mean, std and n gives the range of counts beyond
that Cantelli's inequality allows). Each (claim, env, scenario, variant) has one ``headline`` row: the
typical-run row across runs wherever every configuration it uses has >= 2 seeds, within run otherwise.

Selection claims (C2, C3) are measured on two quantities: the *greedy share* (the final greedy evaluation:
what the trained picker chooses) and the *training share* (all training decisions, the paper's Figure 4
quantity, which includes epsilon-greedy exploration). The headline uses the greedy share wherever the source
has one. Training counts have no within-run interval: consecutive decisions are correlated.

Beside every open verdict, ``n_needed`` is the number of seeds (or episodes) at which the sign test would
decide if every further one agreed with the majority so far, and ``needed`` says it in words ("+2 agreeing
seeds (beyond the bound) would decide it: supported at 5"), or that the seeds split, or that the picker
curves still rise ("train longer"). For the shares' mean rows it is the betting interval's n at the observed
spread (:func:`picker.stats.intervals.betting_n_needed`).

Modules, by job:

- :mod:`.registry`: the claims, one entry each (its words, and its question, bound, parts, pairing and the runs
  it uses at a configuration); a new claim is one new entry.
- :mod:`.table`: the one loop that evaluates every entry on every configuration, and the headlines.
- :mod:`.rows`: a return claim's and a share claim's rows at both levels.
- :mod:`.parts`: a part's verdict from its values (the sign test, betting, Hoeffding, the mean as an estimate).
- :mod:`.verdicts`: bounds, parts, how parts combine, and what would decide an open claim.
- :mod:`.values`: the pairing, per seed and per episode.
- :mod:`.rising`, :mod:`.cost`: whether the curves still rise; what one more seed costs.
"""

from picker.stats.claims.cost import cost_per_seed, seed_seconds
from picker.stats.claims.parts import (affordable, beyond, bounded_part, count_bounds, mean_parts, moments_parts,
                                       pooled_sign_parts, sign_counts, sign_parts)
from picker.stats.claims.registry import CLAIMS, REGISTRY, Ask, Claim, Configuration, Returns, Shares, claim
from picker.stats.claims.rising import LATE_SHARE, late_slope, rising_note
from picker.stats.claims.rows import GREEDY, NO_TRAIN_INTERVAL, ONE_RUN, TRAINING, Rows
from picker.stats.claims.table import SEEDED_KINDS, claims_sequence, claims_table
from picker.stats.claims.values import Values, paired_values
from picker.stats.claims.verdicts import MOST, Bound, Part, combine, deciding, judge, side_verdict, what_decides

__all__ = ["CLAIMS", "GREEDY", "LATE_SHARE", "MOST", "NO_TRAIN_INTERVAL", "ONE_RUN", "REGISTRY", "SEEDED_KINDS",
           "TRAINING", "Ask", "Bound", "Claim", "Configuration", "Part", "Returns", "Rows", "Shares", "Values",
           "affordable", "beyond", "bounded_part", "claim", "claims_sequence", "claims_table", "combine",
           "cost_per_seed", "count_bounds", "deciding", "judge", "late_slope", "mean_parts", "moments_parts",
           "paired_values", "pooled_sign_parts", "rising_note", "seed_seconds", "side_verdict", "sign_counts",
           "sign_parts", "what_decides"]
