"""Nastran bulk data as cards: the lines of a file (``INCLUDE`` followed,
``BEGIN BULK`` to ``ENDDATA``), split into fields (free field with commas,
small field of 8 characters, large field of 16 with ``*``), continuation
lines joined, and Nastran's reals (``1.-3``, ``7.85-9``, ``2.1+5``) read.
`packfatigue.structure.read_bdf` builds a model from these cards.

>>> from pathlib import Path
>>> from packfatigue.structure.bulk import cards_of, nastran_real
>>> _ = Path("one.bdf").write_text("GRID,1,,0.,0.,1.5-3")
>>> c = cards_of(Path("one.bdf"))[0]
>>> c.name, c.int(1, "ID"), c.real(5, "X3")
('GRID', 1, 0.0015)
>>> nastran_real("7.85-9")
7.85e-09
"""

from __future__ import annotations

import builtins
import re
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Card", "cards_of", "nastran_real", "INT"]

INT = re.compile(r"^[+-]?\d+$")
_NASTRAN_REAL = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d+)$")


@dataclass
class Card:
    name: str
    fields: list[str]  # fields[0] is the name; each physical line gives 8 data fields
    file: str
    line: int

    def where(self) -> str:
        return f"{self.file}, line {self.line}"

    def fail(self, msg: str) -> ValueError:
        ident = self.fields[1].strip() if len(self.fields) > 1 else ""
        return ValueError(f"{self.name} {ident} ({self.where()}): {msg}".replace("  ", " "))

    def raw(self, i: int) -> str:
        return self.fields[i].strip() if i < len(self.fields) else ""

    # in this class body `int` names the method below, hence builtins.int in the annotations
    def int(self, i: builtins.int, what: str, default: builtins.int | None = None) -> builtins.int:
        s = self.raw(i)
        if not s:
            if default is None:
                raise self.fail(f"field {i} ({what}) is blank; it needs an integer")
            return default
        if not INT.match(s):
            raise self.fail(f"field {i} ({what}) must be an integer, got {s!r}")
        return int(s)

    def real(self, i: builtins.int, what: str, default: float | None = None) -> float:
        s = self.raw(i)
        if not s:
            if default is None:
                raise self.fail(f"field {i} ({what}) is blank; it needs a number")
            return default
        v = nastran_real(s)
        if v is None:
            raise self.fail(f"field {i} ({what}) must be a number, got {s!r}")
        return v

    def opt_real(self, i: builtins.int, what: str) -> float | None:
        return self.real(i, what) if self.raw(i) else None

    def blank_or(self, i: builtins.int, what: str, *allowed: str) -> None:
        s = self.raw(i).upper()
        if s and s not in allowed:
            ok = " or ".join(repr(a) for a in allowed) if allowed else "blank"
            raise self.fail(f"field {i} ({what}) = {s!r} is not supported; leave it {ok}")


def nastran_real(s: str) -> float | None:
    """A Nastran real: ``1.5``, ``1.5E+3``, ``1.5D3``, ``1.5+3``, ``7.85-9``, or an integer."""
    t = s.upper().replace("D", "E")
    try:
        return float(t)
    except ValueError:
        pass
    m = _NASTRAN_REAL.match(t)
    if m:
        return float(f"{m.group(1)}E{m.group(2)}")
    return None


# --- reading lines into cards ------------------------------------------------


def _split(line: str) -> tuple[str, list[str]]:
    """First field and the data fields of one physical line: 8 fields (free
    and small field) or 4 (large field), padded with blanks."""
    if "," in line:
        parts = [p.strip() for p in line.split(",")]
        head, data = parts[0], parts[1:]
        width = 4 if head.endswith("*") or head.startswith("*") else 8
        if len(data) <= width + 1:
            data = data[:width]  # the field after the data is the continuation marker
        return head, data + [""] * (-len(data) % width)
    line = line.expandtabs(8)
    head = line[:8].strip()
    if head.endswith("*") or head.startswith("*"):
        return head, [line[8 + 16 * k : 24 + 16 * k] for k in range(4)]
    return head, [line[8 + 8 * k : 16 + 8 * k] for k in range(8)]


def _lines(path: Path, stack: tuple[Path, ...]):
    """(file, line number, text) of the bulk data of ``path``, INCLUDEs expanded."""
    try:
        text = path.read_text(errors="replace")
    except OSError as e:
        where = f" (included from {stack[-1]})" if stack else ""
        raise ValueError(f"cannot read the bulk-data file {path}{where}: {e.strerror}") from None
    raw = text.splitlines()
    start = 0
    upper = [r.split("$", 1)[0].strip().upper() for r in raw]
    for i, u in enumerate(upper):
        if re.match(r"^BEGIN\s*,?\s*BULK", u):
            start = i + 1
            break
        if re.match(r"^BEGIN\s", u):
            raise ValueError(f"{path}, line {i + 1}: {raw[i].strip()!r} (superelements) is not supported; "
                             "give a file with one BEGIN BULK section")
    else:
        if not stack and any(u == "CEND" for u in upper):
            raise ValueError(f"{path}: the file has a case control section (CEND) but no BEGIN BULK line")
    i = start
    while i < len(raw):
        line = raw[i].split("$", 1)[0].rstrip()
        u = upper[i]
        if u.startswith("ENDDATA"):
            return
        if u.startswith("INCLUDE"):
            spec = line.strip()[7:].strip()
            first = i
            while spec.count("'") < 2 and i + 1 < len(raw):
                i += 1
                spec += raw[i].split("$", 1)[0].strip()
            name = spec.strip().strip("'").strip()
            if not name:
                raise ValueError(f"{path}, line {first + 1}: INCLUDE without a file name; write INCLUDE 'file.bdf'")
            inc = (path.parent / name).resolve()
            if inc in stack or inc == path.resolve():
                raise ValueError(f"{path}, line {first + 1}: INCLUDE '{name}' includes itself (a cycle)")
            yield from _lines(inc, (*stack, path.resolve()))
        elif line.strip():
            yield str(path), i + 1, line
        i += 1


def cards_of(path: Path) -> list[Card]:
    cards: list[Card] = []
    for file, lineno, line in _lines(path, ()):
        head, data = _split(line)
        if not head or head[0] in "+*":  # a continuation line
            if not cards:
                raise ValueError(f"{file}, line {lineno}: a continuation line with no card before it")
            cards[-1].fields.extend(data)
            continue
        name = head.rstrip("*").upper()
        if not re.match(r"^[A-Z][A-Z0-9]*$", name):
            raise ValueError(f"{file}, line {lineno}: {head!r} is not a bulk-data card name")
        cards.append(Card(name, [name, *data], file, lineno))
    for c in cards:  # whole lines of 8 data fields
        c.fields.extend([""] * (-(len(c.fields) - 1) % 8))
    return cards
