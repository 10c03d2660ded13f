"""Rows of the reproduction: a printed number, where it is printed, and pendulab's value.

Every row says what its "published" column is (:attr:`Comparison.kind`):

=============  ===============================================================================
kind           the published column holds
=============  ===============================================================================
``published``  a number (or claim) the seed document prints, at the place in ``where[0]``;
               only these rows are counted
``derived``    a number computed from printed numbers (their places are in ``where``), e.g.
               the roots of a printed polynomial; shown, not counted as published
``check``      pendulab verifying its own correction (nothing printed to compare with)
``input``      a printed measurement echoed as an input (``τm = 2 s``), not recomputed
=============  ===============================================================================

The places come from ``pendulab/data/seed_numbers.csv`` (one line per printed number: its seed,
the 1-based line of the seed text, the section/equation/table, the value and the text exactly
as printed, with Portuguese decimal commas); a test opens the seed texts and finds each one.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import asdict, dataclass, field
from functools import cache
from importlib import resources
from typing import Any, Literal

__all__ = ["Printed", "Comparison", "Kind", "registry", "printed", "printed_numbers", "compare",
           "claim", "counts", "REGISTRY_CSV"]

#: file name of the registry under ``pendulab/data``
REGISTRY_CSV = "seed_numbers.csv"

Kind = Literal["published", "derived", "check", "input"]


@dataclass(frozen=True)
class Printed:
    """One number (or claim) as a seed document prints it.

    Attributes
    ----------
    key : str
        Registry key, ``"<seed>.<place>.<name>"``.
    seed : str
        ``"000"`` … ``"004"``.
    line : int
        1-based line of the seed text file that prints it.
    place : str
        Section, equation or table (``"Table 8"``, ``"eq. (184)"``, ``"firmware (code line 214)"``).
    value : float or str
        What the rows compare: the number in SI-like units (``6.95 mH`` is ``6.95e-3``), or a
        word for a printed claim (``"stabilizes"``).
    text : str
        Exactly as printed on that line (``"16,26"``, ``"4,214 \\cdot 10^4s"``).
    """

    key: str
    seed: str
    line: int
    place: str
    value: float | str
    text: str

    @property
    def cite(self) -> str:
        """``"Table 8, l. 1352"``."""
        return f"{self.place}, l. {self.line}"

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON)."""
        return asdict(self)


@cache
def registry() -> dict[str, Printed]:
    """Every printed number the reproduction uses, by key (read once from the data file)."""
    src = resources.files("pendulab").joinpath("data", REGISTRY_CSV).read_text(encoding="utf-8")
    rows = csv.DictReader(line for line in src.splitlines() if not line.startswith("#"))
    out: dict[str, Printed] = {}
    for r in rows:
        try:
            value: float | str = float(r["value"])
        except ValueError:
            value = r["value"]
        out[r["key"]] = Printed(r["key"], r["seed"], int(r["line"]), r["place"], value, r["text"])
    return out


def printed(key: str) -> Printed:
    """The registry entry *key* (``KeyError`` names the missing key)."""
    try:
        return registry()[key]
    except KeyError:
        raise KeyError(f"no printed number {key!r} in {REGISTRY_CSV}") from None


_NUMBER = re.compile(
    r"[-+]?(?:\d{1,3}(?:\.\d{3})+,\d+|\d{1,3}(?:\.\d{3}){2,}|\d+(?:[.,]\d+)?)"  # 169.705,9018
    r"(?:\s*(?:\\cdot|\\times|×|\.)\s*10\^\{?([-+]?\d+)\}?)?"  # ·10^{-3}, ×10^{-4}, .10^{-4}
)


def printed_numbers(text: str) -> list[float]:
    """Every number a printed snippet shows, in the seeds' notations.

    Portuguese decimal commas with dots grouping thousands (``169.705,9018``), 001's vectors
    with a space after the comma (``-2210, 37``) and a spaced minus (``- 6, 19``), LaTeX powers
    of ten (``4,214 \\cdot 10^4``, ``1.5×10^{-3}``) and 002's ``2,172.10^{-4}``.
    """
    t = text.replace("$", " ")
    t = re.sub(r"(\d),\s+(\d)", r"\1,\2", t)  # "3, 44" -> "3,44"
    t = re.sub(r"(^|[\s(\[=])([-+])\s+(\d)", r"\1\2\3", t)  # "- 6,19" -> "-6,19"
    out = []
    for m in _NUMBER.finditer(t):
        tok = m.group(0)
        exp = m.group(1)
        mant = re.split(r"\s*(?:\\cdot|\\times|×|\.(?=\s*10\^))", tok)[0] if exp else tok
        if "," in mant:  # Portuguese: dots group thousands, the comma is the decimal mark
            mant = mant.replace(".", "").replace(",", ".")
        try:
            v = float(mant)
        except ValueError:
            continue
        out.append(v * 10.0 ** int(exp) if exp else v)
    return out


@dataclass(frozen=True)
class Comparison:
    """One row: a published number (or claim) next to pendulab's value, with its provenance.

    Attributes
    ----------
    seed, item : str
        Seed document and what the row checks.
    published, computed : float or str
        The document's value (see :attr:`kind`) and pendulab's, computed when the row is built.
    verdict : {"agrees", "differs"}
    rel_error : float or None
        ``|computed - published| / |published|`` for numbers.
    note : str
        Why they differ (always given for "differs"), or what an agreement rests on.
    kind : {"published", "derived", "check", "input"}
        See the module table; only ``published`` rows are counted.
    where : tuple of Printed
        Where the published value is printed (first) and the printed inputs the row uses.
    tolerance : str
        The agreement rule applied (``"0.5 %"``, ``"to the cent"``...).
    """

    seed: str
    item: str
    published: float | str
    computed: float | str
    verdict: str  # "agrees" | "differs"
    rel_error: float | None = None
    note: str = ""
    kind: str = "published"
    where: tuple[Printed, ...] = field(default_factory=tuple)
    tolerance: str = ""

    @property
    def source(self) -> str:
        """Where the published value is printed (``""`` for check rows)."""
        return "; ".join(p.cite for p in self.where[:1]) if self.where else ""

    @property
    def anchor(self) -> str:
        """A stable HTML id for the row (readable slug + a short digest of the item)."""
        import hashlib

        slug = re.sub(r"[^a-z0-9]+", "-", self.item.lower()).strip("-")[:48].rstrip("-")
        digest = hashlib.sha1(self.item.encode("utf-8")).hexdigest()[:6]
        return f"row-{self.seed}-{slug}-{digest}"

    def to_dict(self) -> dict:
        """Plain dict (JSON)."""
        d = asdict(self)
        d["source"] = self.source
        return d


def _tol_text(rtol: float, atol: float) -> str:
    parts = []
    if rtol:
        parts.append(f"{100 * rtol:g} %")
    if atol:
        parts.append(f"±{atol:g}")
    return " or ".join(parts) or "exact"


def compare(
    seed: str, item: str, published: Printed | float, computed: float, *, rtol: float = 5e-3,
    atol: float = 0.0, why: str = "", note: str = "", kind: Kind = "published",
    where: tuple[Printed, ...] = (), tolerance: str = "",
) -> Comparison:
    """Compare one number: ``agrees`` within ``rtol`` (relative) or ``atol`` (absolute).

    *published* is a registry entry (its value is compared, its place cited first) or, for
    derived and check rows, a plain number. *why* is shown when the row differs, *note* always.
    """
    src: tuple[Printed, ...] = ()
    if isinstance(published, Printed):
        src = (published,)
        pv = published.value
        if not isinstance(pv, float):
            raise TypeError(f"{published.key}: printed value {pv!r} is not a number")
    else:
        pv = float(published)
    if kind == "published" and not src:
        raise ValueError(f"{item}: a published row needs the place its number is printed")
    c = float(computed)
    # a relative error says nothing when either side is 0 (then only atol decides)
    rel = abs(c - pv) / abs(pv) if pv != 0 and c != 0 else None
    ok = math.isfinite(c) and abs(c - pv) <= max(rtol * abs(pv), atol)
    text = note if ok else " ".join(x for x in (why, note) if x)
    return Comparison(seed, item, pv, c, "agrees" if ok else "differs", rel, text, kind,
                      src + tuple(where), tolerance or _tol_text(rtol, atol))


def claim(
    seed: str, item: str, published: Printed, computed: float | str, ok: bool, *, note: str = "",
    why: str = "", where: tuple[Printed, ...] = (), tolerance: str = "", kind: Kind = "published",
    shown: str | float | None = None,
) -> Comparison:
    """A printed claim (a word, an inequality, a sign) judged by *ok*.

    *shown* replaces the printed value in the published column (e.g. ``"≥ 7.0"``).
    """
    pub = shown if shown is not None else published.value
    text = note if ok else " ".join(x for x in (why, note) if x)
    return Comparison(seed, item, pub, computed, "agrees" if ok else "differs", None, text, kind,
                      (published, *where), tolerance or "claim")


def counts(rows: list[Comparison]) -> dict[str, int]:
    """Published numbers checked / agreeing / differing; derived, check and input rows; and the
    printed numbers of the rows' seeds the registry lists but no row uses (``unchecked``).

    Pass all of a seed's rows for a meaningful ``unchecked``.
    """
    pub = [r for r in rows if r.kind == "published"]
    seeds = {r.seed for r in rows}
    used = {p.key for r in rows for p in r.where}
    listed = {k for k, p in registry().items() if p.seed in seeds}
    return {
        "printed": len(pub),
        "agree": sum(r.verdict == "agrees" for r in pub),
        "differ": sum(r.verdict != "agrees" for r in pub),
        "unchecked": len(listed - used),
        "derived": sum(r.kind == "derived" for r in rows),
        "checks": sum(r.kind == "check" for r in rows),
        "checks_failed": sum(r.kind == "check" and r.verdict != "agrees" for r in rows),
        "inputs": sum(r.kind == "input" for r in rows),
    }
