"""The automaton-variant option, one name for every command that takes it.

Every command that runs or shows an automaton takes ``--variant VARIANT``
(``crs run``, ``crs repl``, ``crs bench``, ``crs fsa``, ``crs check``; ``crs
experiment`` names the variant in each arm, ``crs:VARIANT``; ``crs replay``
reads it from the trace). The older name ``--fsa`` is kept as a hidden,
deprecated alias where it existed (``run``, ``repl``, ``bench``, ``fsa``), so
old scripts keep working; it is not shown in ``--help``.
"""

from __future__ import annotations

import argparse
from typing import Sequence

from crs_py.variants import VARIANTS, canonical_variant

#: Where the option's value goes in the parsed namespace.
DEST = "variant"


def add_variant_option(parser: argparse.ArgumentParser, help_text: str, *,
                       choices: Sequence[str] = VARIANTS, default: str = "new",
                       fsa_alias: bool = True) -> None:
    """Add ``--variant`` (and, if ``fsa_alias``, the hidden ``--fsa``) to ``parser``.

    Args:
        parser: The command's parser.
        help_text: The option's help line.
        choices: The accepted values (after aliases such as ``legacy_s_jumps``
            are replaced by the variant they name).
        default: The value without the option.
        fsa_alias: Also accept ``--fsa`` (deprecated, hidden from the help).
    """
    parser.add_argument("--variant", dest=DEST, choices=tuple(choices), type=canonical_variant,
                        default=default, help=help_text)
    if fsa_alias:
        parser.add_argument("--fsa", dest=DEST, choices=tuple(choices), type=canonical_variant,
                            default=default, help=argparse.SUPPRESS)


__all__ = ["DEST", "add_variant_option"]
