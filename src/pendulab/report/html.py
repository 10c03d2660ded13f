"""Small HTML helpers: escaping, tables, numbers, embedded figures and the page skeleton.

Everything produced here is self-contained: figures are ``data:`` URIs, the style sheet is
inline, equations are MathML (rendered natively by the browser), and nothing refers to a
network address.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Iterable, Sequence
from typing import Any

__all__ = ["esc", "fmt", "num_attr", "table", "png_figure", "mathml_number", "poly_mathml", "page"]


def esc(text: Any) -> str:
    """HTML-escape ``str(text)``."""
    return html.escape(str(text), quote=True)


def fmt(v: Any, digits: int = 6) -> str:
    """A number as text (``digits`` significant figures); strings, lists and None pass through."""
    if v is None:
        return "\u2014"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, complex):
        if abs(v.imag) <= 1e-12 * max(1.0, abs(v)):
            return fmt(v.real, digits)
        sign = "+" if v.imag >= 0 else "\u2212"
        return f"{fmt(v.real, digits)} {sign} {fmt(abs(v.imag), digits)}j"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return f"{v + 0.0:.{digits}g}"  # + 0.0: no "-0"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(fmt(x, digits) for x in v) + "]"
    try:  # numpy scalars
        return fmt(v.item(), digits)
    except AttributeError:
        return str(v)


def num_attr(v: Any) -> str:
    """Exact machine value for a ``data-*`` attribute (``repr`` of floats, text otherwise)."""
    if isinstance(v, float):
        return repr(v)
    try:
        return repr(float(v.item()))  # numpy scalar
    except AttributeError:
        return str(v)


def table(
    header: Sequence[str],
    rows: Iterable[Sequence[str]],
    *,
    cls: str = "",
    row_attrs: Iterable[str] | None = None,
    caption: str = "",
) -> str:
    """An HTML table; cells are inserted as given (escape them first)."""
    attrs = list(row_attrs) if row_attrs is not None else None
    out = [f'<table class="{esc(cls)}">' if cls else "<table>"]
    if caption:
        out.append(f"<caption>{caption}</caption>")
    out.append("<thead><tr>" + "".join(f"<th>{h}</th>" for h in header) + "</tr></thead><tbody>")
    for i, r in enumerate(rows):
        a = f" {attrs[i]}" if attrs else ""
        out.append(f"<tr{a}>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def png_figure(png: bytes, *, alt: str, caption: str = "") -> str:
    """A ``<figure>`` with the PNG embedded as a base64 ``data:`` URI."""
    b64 = base64.b64encode(png).decode("ascii")
    cap = f"<figcaption>{caption}</figcaption>" if caption else ""
    return f'<figure><img alt="{esc(alt)}" src="data:image/png;base64,{b64}">{cap}</figure>'


def mathml_number(c: float, digits: int = 5) -> str:
    """A number as MathML (``1.23×10<sup>-4</sup>`` for small and large magnitudes)."""
    s = f"{abs(c):.{digits}g}"
    if "e" in s:
        mant, exp = s.split("e")
        return (f"<mn>{mant}</mn><mo>\u00d7</mo><msup><mn>10</mn><mn>{int(exp)}</mn></msup>")
    return f"<mn>{s}</mn>"


def poly_mathml(coeffs: Sequence[float], var: str = "s", digits: int = 5) -> str:
    """MathML ``<mrow>`` of a polynomial given highest power first (zero terms dropped)."""
    n = len(coeffs) - 1
    parts: list[str] = []
    for i, c in enumerate(coeffs):
        c = float(c)
        k = n - i
        if c == 0.0:
            continue
        sign = "\u2212" if c < 0 else "+"
        if parts or sign == "\u2212":
            parts.append(f"<mo>{sign}</mo>")
        mag = abs(c)
        power = "" if k == 0 else (f"<mi>{var}</mi>" if k == 1 else
                                   f"<msup><mi>{var}</mi><mn>{k}</mn></msup>")
        if k == 0 or not math.isclose(mag, 1.0, rel_tol=1e-12):
            parts.append(mathml_number(mag, digits))
            if power:
                parts.append("<mo>&InvisibleTimes;</mo>")
        parts.append(power)
    if not parts:
        parts = ["<mn>0</mn>"]
    return "<mrow>" + "".join(parts) + "</mrow>"


CSS = """
:root { --fg:#1d2330; --muted:#5b6475; --line:#d5dae3; --ok:#1d7a3a; --bad:#b3261e; --bg:#fbfcfe; }
* { box-sizing: border-box; }
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif;
       color: var(--fg); background: var(--bg); margin: 0 auto; max-width: 1180px;
       padding: 1.2rem 2rem 4rem; }
h1 { font-size: 1.7rem; margin: .4rem 0 .2rem; }
h2 { font-size: 1.35rem; border-bottom: 2px solid var(--line); padding-bottom: .2rem; margin-top: 2.6rem; }
h3 { font-size: 1.1rem; margin-top: 1.8rem; }
h4 { font-size: 1rem; margin: 1.2rem 0 .4rem; }
p.meta, .muted { color: var(--muted); }
table { border-collapse: collapse; margin: .5rem 0 1rem; font-size: .88rem; }
th, td { border: 1px solid var(--line); padding: .22rem .5rem; vertical-align: top; text-align: left; }
th { background: #eef1f6; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr.agrees td.verdict { color: var(--ok); font-weight: 600; }
tr.differs td.verdict { color: var(--bad); font-weight: 600; }
td.note { max-width: 38rem; color: #333a48; }
nav ol.toc { padding-left: 1.4rem; margin: .3rem 0 1rem; }
nav ol.toc > li { margin: .25rem 0; }
nav .parts { font-size: .82rem; color: var(--muted); margin: .1rem 0 .2rem; line-height: 1.6; }
nav .parts a { white-space: nowrap; }
q.printed { font-family: ui-monospace, "DejaVu Sans Mono", monospace; font-size: .8rem;
            background: #f4efe6; padding: 0 .2rem; quotes: "“" "”"; }
details.inputs { font-size: .8rem; color: var(--muted); }
ul.verdicts { padding-left: 1.2rem; margin: .2rem 0 .8rem; }
ul.verdicts li { margin: .18rem 0; font-size: .9rem; }
ul.verdicts .why { color: #333a48; }
.num.bad { color: var(--bad); font-weight: 600; }
.num.ok { color: var(--ok); font-weight: 600; }
em.kind { color: var(--muted); font-size: .8rem; }
tr.cmp { scroll-margin-top: 3rem; }
tr.cmp:target { outline: 3px solid #c9a227; background: #fff8e1; }
table.comparisons td:nth-child(6) { max-width: 16rem; font-size: .82rem; }
figure { margin: .6rem 0 1.2rem; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--line); background: #fff; }
figcaption { color: var(--muted); font-size: .85rem; }
div.eq { overflow-x: auto; overflow-y: hidden; padding: .1rem 0; }
math[display="block"] { margin: .4rem 0; font-size: 1.0rem; }
pre { background: #f1f3f7; border: 1px solid var(--line); padding: .5rem .7rem; overflow-x: auto;
      font-size: .8rem; white-space: pre-wrap; word-break: break-word; }
details > summary { cursor: pointer; color: var(--muted); }
.placeholder { border: 2px dashed #c9a227; background: #fff8e1; padding: .6rem .9rem; }
ul.notes li { margin-bottom: .3rem; }
.warn { color: #8a5300; }
"""


def page(title: str, body: str) -> str:
    """A complete HTML document with the inline style sheet."""
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
        f"<title>{esc(title)}</title>\n<style>{CSS}</style>\n</head>\n<body>\n{body}\n</body>\n</html>\n"
    )
