"""The primitive sets gpvac knows, by name: one explicit list, looked up by name or id.

The bare name of a set means its FIRST version (``vacuum`` is ``vacuum-1``, the paper's pool,
whatever later versions add); ``BASE.adfs.A0.A1...`` is BASE with ADFs of those arities.
"""

from __future__ import annotations

from gpvac.errors import ProgramError
from gpvac.primitives._table import PrimitiveSet
from gpvac.primitives.adf import branched_set, split_set_id
from gpvac.primitives.lawnmower import LAWNMOWER
from gpvac.primitives.vacuum import VACUUM, VACUUM2, VACUUM3, VACUUM4, VACUUM5, VACUUM6, VACUUM7

#: Every registered set, oldest version of each name first.
SETS: tuple[PrimitiveSet, ...] = (LAWNMOWER, VACUUM, VACUUM2, VACUUM3, VACUUM4, VACUUM5, VACUUM6, VACUUM7)

_BY_NAME: dict[str, PrimitiveSet] = {}
for _pset in SETS:
    _BY_NAME.setdefault(_pset.name, _pset)
    _BY_NAME[_pset.id] = _pset


def get_primitive_set(name: str) -> PrimitiveSet:
    """Look up a primitive set by name (``vacuum``: its first version) or versioned id
    (``vacuum-1``, ``vacuum-2``), or a set with ADFs (``vacuum-1.adfs.2``)."""
    try:
        return _BY_NAME[name]
    except KeyError:
        branched = split_set_id(name)  # BASE.adfs.A0.A1...: a set with ADFs
        if branched is not None:
            base_id, arities = branched
            return branched_set(get_primitive_set(base_id), arities)
        raise ProgramError(f"unknown primitive set {name!r}; known: {', '.join(primitive_set_ids())}") from None


def primitive_set_ids() -> list[str]:
    """The versioned ids of every registered set, sorted."""
    return sorted({p.id for p in SETS})
