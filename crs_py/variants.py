"""The automaton variants and their names (no Prolog needed to check a name).

The Prolog side defines the tables (``prolog/fsa.pl``, ``fsa_variant/1``); this module
names them for the Python side and the command line, so that a bad name is refused
before an engine starts.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from crs_py.errors import ParameterError
from crs_py.interfaces import Variant

VARIANTS: tuple[str, ...] = tuple(v.value for v in Variant)
"""The automaton variants: the paper's (``new``) and two readings of the earlier one [21]:
``legacy`` (the paper's text: direct jumps out of ``s`` only) and ``legacy_direct``
(direct jumps out of every known state)."""

VARIANT_ALIASES: Mapping[str, str] = MappingProxyType({"legacy_s_jumps": "legacy"})
"""Other names of variants: ``legacy_s_jumps`` says what ``legacy`` is."""


def canonical_variant(variant: str) -> str:
    """``variant`` with an alias replaced by the variant it names (others unchanged)."""
    return VARIANT_ALIASES.get(variant, variant)


def check_variant(variant: str) -> str:
    """Return the variant that ``variant`` names (one of :data:`VARIANTS`, or an alias).

    Raises:
        ParameterError: Any other value (key ``variant``).
    """
    chosen = canonical_variant(variant) if isinstance(variant, str) else variant
    if chosen not in VARIANTS:
        known = ", ".join((*VARIANTS, *VARIANT_ALIASES))
        raise ParameterError("variant", f"{variant!r} is not one of {known}")
    return chosen


__all__ = ["VARIANTS", "VARIANT_ALIASES", "canonical_variant", "check_variant"]
