"""The test tiers (docs/tests.md), read by tests/conftest.py and tests/test_docs.py.

A test marked with any of :data:`SLOW_TIERS` is in the slow tier, every other test in the fast tier.
"""

#: the markers of the slow tier (registered, with what each means, in pyproject.toml)
SLOW_TIERS = ("slow", "browser", "latex", "qemu", "cluster")
#: the values of ``pytest --tier``
TIERS = ("fast", "slow", "all")
