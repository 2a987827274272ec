"""What every stats table shares: the settings of the ``stats`` config section and each table's columns.

Column meanings are documented in ``picker/stats/__init__.py``; the columns themselves come from the table
registry in ``picker/layout.py``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from picker import layout
from picker.config import schema_default

KEYS = list(layout.KEYS)
#: table -> columns, from the registry in picker/layout.py
COLUMNS: dict[str, list[str]] = {name: list(table.columns) for name, table in layout.TABLES.items()}


@dataclass(frozen=True)
class Settings:
    """Statistics settings (the config's ``stats`` section); every default is the config schema's."""

    confidence: float = schema_default("stats.confidence")
    bootstrap_reps: int = schema_default("stats.bootstrap_reps")
    seed: int = schema_default("stats.seed")
    moving_average: int = schema_default("stats.moving_average")
    reference: str = schema_default("stats.reference")  # best_member | env_spec
    profile_points: int = schema_default("stats.profile_points")
    efficiency_points: int = schema_default("stats.efficiency_points")  # at most this many evenly spaced steps per efficiency curve
    within: float = schema_default("stats.claims.within")  # claim C1: picker within +-within of its sub-policies
    even_tolerance: float = schema_default("stats.claims.even_tolerance")  # claim C2: largest share at most 1/M + this
    greedy_share: float = schema_default("stats.claims.greedy_share")  # claim C3: share of the best member above this
    synergy_terms: tuple[int, int] = tuple(schema_default("stats.claims.synergy_terms"))  # claim C4: terms in this closed range
    long_term: int = schema_default("stats.claims.long_term")  # claim C5: terms above this are "too long"
    oracle_share: float = schema_default("stats.claims.oracle_share")  # claim C6: the picker reaches this share of the oracle's return
    affordable_seeds: int = schema_default("stats.claims.affordable_seeds")  # claims: "seeds it would take" beyond this are not affordable
    affordable_episodes: int = schema_default("stats.claims.affordable_episodes")  # claims: likewise for episodes at the within-run level
    split_distance: float | None = schema_default("stats.claims.split_distance")  # scenarios: not built beyond this (null: no check)
    floor: float | None = schema_default("stats.claims.floor")  # scenarios: members this far from random to best (null: no check)
    reference_scores: dict[str, dict[str, float]] = field(default_factory=dict)  # env -> {random, expert}
    #: the sequential audit's planned cumulative seed counts (picker/stats/audit.py); () for a fixed design
    looks: tuple[int, ...] = ()
    #: picker seeds at the look the claims are computed at (the sequential audit's; 0 for a fixed design)
    n_seeds: int = 0

    @property
    def checks(self) -> tuple[float | None, float | None, int | None]:
        """(split distance, floor, first seeds) of :func:`picker.stats.scenario_checks.not_built`: the random-actions
        return of the floor is taken over the first look's seeds, fixed before any claim is decided."""
        return self.split_distance, self.floor, (self.looks[0] if self.looks else None)

    def looks_valid(self, valid_from: int, n: int) -> int:
        """How many of the planned looks a method valid from ``valid_from`` can decide at, for a part with ``n``
        samples at this look (``n / n_seeds`` samples per seed, e.g. C5's runs of several terms): the number of
        intervals a Bonferroni correction over looks divides alpha among. 1 for a fixed design."""
        if not self.looks:
            return 1
        per_seed = max(1.0, n / self.n_seeds) if self.n_seeds else 1.0
        return max(1, sum(1 for m in self.looks if m * per_seed >= valid_from))

    @classmethod
    def from_config(cls, section: dict[str, Any] | None, reference_scores: dict[str, dict[str, float]]) -> "Settings":
        s = dict(section or {})
        claims = dict(s.pop("claims", {}) or {})
        fields = {k: v for k, v in s.items() if k in cls.__dataclass_fields__}
        fields.update({k: v for k, v in claims.items() if k in cls.__dataclass_fields__})
        if "synergy_terms" in fields:
            fields["synergy_terms"] = tuple(int(t) for t in fields["synergy_terms"])
        return cls(**fields, reference_scores=reference_scores)


def table_frame(name: str, rows: list[dict[str, Any]]) -> pd.DataFrame:
    """Table ``name`` from ``rows``, with its registered columns in order (header only when there are no rows)."""
    return pd.DataFrame(rows, columns=COLUMNS[name]) if rows else pd.DataFrame(columns=COLUMNS[name])
