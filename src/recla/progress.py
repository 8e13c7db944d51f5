"""Progress of long steps, reported without I/O in the numerics.

A long computation takes a ``progress`` callable and calls it with a short message at each
step. Over a sequence of like steps (the truncations of a sweep) it iterates through
:func:`track`: a progress object with a ``track(items, what)`` method (the command line's,
which draws a tqdm bar on a terminal) is asked to wrap the items; a plain callable gets one
message when the steps start.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import TypeVar

T = TypeVar("T")

Progress = Callable[[str], None]
"""Called with a short message at each step of a long computation."""


def track(progress: Progress | None, items: Sequence[T], what: str) -> Iterable[T]:
    """Iterate over ``items``, reporting progress as ``progress`` can.

    Parameters
    ----------
    progress : callable or None
        With a ``track(items, what)`` method, that method's iterable is returned (a progress
        bar); otherwise ``progress`` is called once with ``"<what>: <n> steps"``.
    items : sequence
    what : str
        What the steps are, for the bar's or the message's text.
    """
    if progress is None:
        return items
    method = getattr(progress, "track", None)
    if callable(method):
        return method(items, what)
    progress(f"{what}: {len(items)} steps")
    return items
