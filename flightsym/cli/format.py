"""Plain-text tables for human-readable command output."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["print_table", "format_table", "fmt"]


def fmt(value: Any, digits: int = 6) -> str:
    """A real or complex number in compact form (``g`` format); other values with ``str``."""
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    if isinstance(value, complex):
        if value.imag == 0:
            return f"{value.real:.{digits}g}"
        return f"{value.real:.{digits}g}{value.imag:+.{digits}g}j"
    return str(value)


def format_table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """Left-aligned columns separated by two spaces, with a rule under the header."""
    cells = [[fmt(c) for c in row] for row in rows]
    widths = [len(h) for h in headers]
    for row in cells:
        for i, c in enumerate(row):
            widths[i] = max(widths[i], len(c))
    line = "  ".join(h.ljust(w) for h, w in zip(headers, widths, strict=True))
    out = [line.rstrip(), "  ".join("-" * w for w in widths)]
    out += ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip() for row in cells]
    return "\n".join(out)


def print_table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
    """Print :func:`format_table`."""
    print(format_table(headers, rows))
