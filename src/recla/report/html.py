"""A static HTML page for people: escaped text, tables and figures, readable offline.

The page has no script and fetches nothing: its style is inline, the favicon is an empty data
URI (so a browser does not ask for ``/favicon.ico``), and images are PNG files beside it,
referenced by relative paths and loaded eagerly (never ``loading="lazy"``).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from html import escape
from typing import Any

import numpy as np

STYLE = """
body { font-family: "DejaVu Sans", Arial, sans-serif; margin: 1.5em auto; max-width: 78em;
       padding: 0 1em; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; margin-top: 2em; }
h3 { margin-top: 1.5em; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.6em; }
th { background: #f0f0f0; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.code { font-family: "DejaVu Sans Mono", monospace; font-size: 0.85em; }
tr.filtered td { color: #888; }
span.flag { color: #b35900; font-weight: bold; }
.verdict-good { color: #1a7f37; } .verdict-fair { color: #9a6700; }
.verdict-poor { color: #cf222e; } .verdict-unknown { color: #57606a; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #555; }
p.note { font-size: 0.9em; color: #555; }
nav a { margin-right: 1em; }
"""


def number(value: Any, digits: int = 5) -> str:
    """A number for a table cell: ``digits`` significant digits, "" for NaN."""
    if isinstance(value, str):
        return value
    x = float(value)
    if not np.isfinite(x):
        return ""
    return f"{x:.{digits}g}"


def cell(value: Any, klass: str = "") -> str:
    """One ``<td>``: numbers right-aligned, text escaped; a ``Markup`` value is inserted as
    it is."""
    if isinstance(value, Markup):
        return f'<td class="{klass}">{value.html}</td>' if klass else f"<td>{value.html}</td>"
    if isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool):
        return f'<td class="num">{escape(number(value))}</td>'
    return f'<td class="{klass}">{escape(str(value))}</td>' if klass else \
        f"<td>{escape(str(value))}</td>"


class Markup:
    """HTML that is inserted as it is (already escaped)."""

    def __init__(self, html: str) -> None:
        self.html = html


def table(
    headers: Sequence[str],
    rows: Iterable[Sequence[Any]],
    table_id: str = "",
    row_classes: Sequence[str] | None = None,
) -> str:
    """An HTML table (no header row for empty ``headers``); ``row_classes[k]`` is the class
    of body row ``k`` (optional)."""
    head = "".join(f"<th>{escape(h)}</th>" for h in headers)
    thead = f"<thead><tr>{head}</tr></thead>" if headers else ""
    body = []
    for k, row in enumerate(rows):
        klass = row_classes[k] if row_classes is not None and row_classes[k] else ""
        attr = f' class="{klass}"' if klass else ""
        body.append(f"<tr{attr}>" + "".join(cell(v) for v in row) + "</tr>")
    ident = f' id="{escape(table_id)}"' if table_id else ""
    return (f"<table{ident}>{thead}<tbody>\n" + "\n".join(body)
            + "\n</tbody></table>\n")


def figure(src: str, caption: str, alt: str = "") -> str:
    """An image file beside the page, with a caption."""
    return (f'<figure><img src="{escape(src)}" alt="{escape(alt or caption)}">'
            f"<figcaption>{escape(caption)}</figcaption></figure>\n")


def heading(level: int, text: str, anchor: str = "") -> str:
    """``<hN>`` with an optional id."""
    ident = f' id="{escape(anchor)}"' if anchor else ""
    return f"<h{level}{ident}>{escape(text)}</h{level}>\n"


def paragraph(text: str, klass: str = "") -> str:
    """An escaped paragraph."""
    attr = f' class="{klass}"' if klass else ""
    return f"<p{attr}>{escape(text)}</p>\n"


def page(title: str, body: Iterable[str], nav: Sequence[tuple[str, str]] = ()) -> str:
    """The whole document: head with inline style and an empty favicon, then ``body``."""
    links = "".join(f'<a href="#{escape(a)}">{escape(t)}</a>' for a, t in nav)
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
        f"<title>{escape(title)}</title>\n<link rel=\"icon\" href=\"data:,\">\n"
        f"<style>{STYLE}</style>\n</head>\n<body>\n<h1>{escape(title)}</h1>\n"
        + (f"<nav>{links}</nav>\n" if links else "")
        + "".join(body)
        + "</body>\n</html>\n"
    )
