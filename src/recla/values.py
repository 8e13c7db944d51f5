"""The base of recla's containers: frozen values changed by making new ones.

Every container is ``@dataclass(frozen=True, eq=False, kw_only=True)`` (``eq=False`` because
it holds arrays, whose ``==`` is elementwise) and derives from :class:`Value`. A change is a new
value::

    stiffer = fe.with_(K=1.3 * fe.K)

``with_`` is :func:`dataclasses.replace`, so ``__post_init__`` checks the new value's shapes as
it checked the old one's. Nothing is ever mutated in place. What was derived from a changed
field is not formed anew: a Craig-Bampton component's boundary forces ``ifl`` come from its
``K``, so a stiffer one is ``with_interface_recovery(cb.with_(K=1.3 * cb.K))`` (the model
check refuses an ``ifl`` that does not match its ``K``).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Self


class Value:
    """Mixin of the frozen containers: :meth:`with_` returns a changed copy."""

    def with_(self, **changes: Any) -> Self:
        """A new value with the given fields replaced (and checked again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]

