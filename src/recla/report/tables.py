"""Text tables for people: Markdown tables of numbers."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def table(headers: Sequence[str], rows: Sequence[Sequence[Any]], floatfmt: str = ".4g") -> str:
    """A Markdown table; floats formatted with ``floatfmt``."""

    def cell(value: Any) -> str:
        if isinstance(value, float | np.floating):
            return format(float(value), floatfmt)
        return str(value)

    cells = [[cell(v) for v in row] for row in rows]
    widths = [max(len(h), *(len(r[k]) for r in cells)) for k, h in enumerate(headers)]
    line = "| " + " | ".join(h.ljust(w) for h, w in zip(headers, widths, strict=True)) + " |"
    rule = "|" + "|".join("-" * (w + 2) for w in widths) + "|"
    body = ["| " + " | ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) + " |"
            for r in cells]
    return "\n".join([line, rule, *body]) + "\n"
