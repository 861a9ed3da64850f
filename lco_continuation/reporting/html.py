"""HTML building blocks of the report: tables of already formatted text, figures
embedded as data URIs (the page needs no other file), the page's style."""
from __future__ import annotations

import base64
from html import escape
from pathlib import Path
from typing import Iterable, Optional, Sequence

STYLE = """
body{font-family:system-ui,sans-serif;max-width:1320px;margin:auto;padding:0.6em 1.2em;color:#111}
h1{font-size:1.5em;margin:0.2em 0}h2{font-size:1.25em;border-bottom:1px solid #ccc;margin-top:1.4em}
h3{font-size:1.05em;margin:0.8em 0 0.3em}
p.case{margin:0.2em 0 0.8em;color:#333}
table{border-collapse:collapse;margin:0.4em 0}
td,th{border:1px solid #bbb;padding:3px 7px;font-size:92%;vertical-align:top;text-align:left}
th{background:#f0f0f0}td.num{text-align:right;white-space:nowrap}
.answers{display:flex;flex-wrap:wrap;gap:1em;margin:0.5em 0}
.answer{border:1px solid #888;border-radius:6px;padding:0.5em 0.9em;flex:1 1 380px;background:#fafafa}
.answer .big{font-size:1.6em;font-weight:600;margin:0.1em 0}
.answer .why{font-size:90%;color:#333}
.box{border:1px solid #d9a400;background:#fff8e1;border-radius:6px;padding:0.3em 0.9em;margin:0.6em 0}
.box ul{margin:0.3em 0;padding-left:1.2em}.box li{margin:0.2em 0;font-size:92%}
.nw{white-space:nowrap}.swatch{display:inline-block;width:0.9em;height:0.9em;border-radius:2px;margin-right:0.35em;vertical-align:-0.1em}
figure{margin:0.8em 0}figure img{max-width:100%;height:auto;border:1px solid #eee}
figcaption{font-size:90%;color:#333;max-width:1100px}
details{margin:0.5em 0}pre{background:#f4f4f4;padding:0.5em;font-size:85%;overflow:auto}
nav{font-size:92%;margin:0.3em 0 0.6em}
"""


def cell(text, numeric: bool = False) -> str:
    cls = ' class="num"' if numeric else ""
    return f"<td{cls}>{text}</td>"


def table(rows: Iterable[Sequence], header: Optional[Sequence[str]] = None,
          numeric: Sequence[int] = (), raw: Sequence[int] = ()) -> str:
    """A table of text cells (escaped, except the columns in ``raw``, which hold HTML);
    columns in ``numeric`` are right-aligned."""
    out = ["<table>"]
    if header:
        out.append("<tr>" + "".join(f"<th>{escape(str(h))}</th>" for h in header) + "</tr>")
    for r in rows:
        out.append("<tr>" + "".join(
            cell(str(c) if i in raw else escape(str(c)), i in numeric) for i, c in enumerate(r))
            + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def key_value(rows: Iterable[Sequence]) -> str:
    """A two-column table: quantity, value (both text)."""
    return table(rows, ("quantity", "value"))


def data_uri(path: Path) -> str:
    """``data:image/png;base64,...`` of a PNG file."""
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")


def figure(path: Path, caption: str) -> str:
    """The PNG at ``path`` embedded in the page, with its caption ('' if absent)."""
    path = Path(path)
    if not path.exists():
        return ""
    return (f'<figure><img src="{data_uri(path)}" alt="{escape(path.name)}">'
            f"<figcaption>{escape(caption)} <i>({escape(path.name)})</i></figcaption></figure>")


def swatch(color: str, text: str = "") -> str:
    """A colour square and ``text`` beside it, on one line."""
    return (f'<span class="nw"><span class="swatch" style="background:{escape(color)}"></span>'
            f"{escape(text)}</span>")


def box(title: str, items: Sequence[str]) -> str:
    """A highlighted box with a list (nothing where ``items`` is empty)."""
    if not items:
        return ""
    lis = "".join(f"<li>{escape(i)}</li>" for i in items)
    return f'<div class="box"><b>{escape(title)}</b><ul>{lis}</ul></div>'


def page(title: str, body: Sequence[str]) -> str:
    return (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>{escape(title)}</title><style>{STYLE}</style></head><body>\n"
            + "\n".join(b for b in body if b) + "\n</body></html>\n")
