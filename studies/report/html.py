"""Markdown → one self-contained HTML page (stdlib only; no network, no scripts).

The report's markdown is written by :mod:`studies.report.sections`, so the
converter handles exactly the subset those use:

- ``#``…``####`` headings (with ``id`` anchors), paragraphs, ``---`` rules;
- ``- `` bullet lists (one level); ``> `` notes (blockquotes);
- pipe tables (``|---:|`` right-aligns a column); fenced code blocks;
- an image alone on a line, ``![caption](figures/name.png)``, becomes a
  ``<figure>`` whose PNG is embedded as a base64 ``data:`` URI;
- inline ``code``, ``**bold**``, ``*italic*``, ``[text](url)``.

Everything else is text: the markdown is HTML-escaped before any markup is
added, so names such as ``FST->MRT`` survive.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Callable

__all__ = ["markdown_to_html", "render_page", "slug"]

_IMAGE = re.compile(r"^!\[(?P<alt>[^\]]*)\]\((?P<src>[^)\s]+)\)$")
_HEADING = re.compile(r"^(?P<level>#{1,4})\s+(?P<text>.+?)\s*$")
_TABLE_RULE = re.compile(r"^\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?$")

CSS = """
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; color: #1a1a1a;
       max-width: 1100px; margin: 2em auto; padding: 0 1.5em; line-height: 1.45; }
h1 { border-bottom: 3px solid #2b5797; padding-bottom: .2em; }
h2 { border-bottom: 1px solid #bbb; margin-top: 2.2em; padding-bottom: .15em; }
h3 { margin-top: 1.6em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: .3em .6em; vertical-align: top; }
th { background: #eef2f8; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
tr:nth-child(even) td { background: #fafafa; }
blockquote { border-left: 4px solid #e0a800; background: #fff8e1; margin: 1em 0;
             padding: .5em 1em; }
figure { margin: 1.2em 0; text-align: center; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: .9em; color: #444; margin-top: .3em; }
pre { background: #f5f5f5; border: 1px solid #ddd; padding: .7em; overflow-x: auto;
      font-size: .85em; }
code { font-family: "DejaVu Sans Mono", Menlo, monospace; font-size: .92em; }
nav ul { columns: 2; }
"""


def slug(text: str) -> str:
    """Anchor id of a heading: lower case, words joined by ``-``."""
    text = re.sub(r"<[^>]+>", "", text)
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"


def _inline(text: str) -> str:
    """Inline markup on already-escaped text (code spans protected first)."""
    spans: list[str] = []

    def keep(m):
        spans.append(f"<code>{m.group(1)}</code>")
        return f"\x00{len(spans) - 1}\x00"

    text = re.sub(r"`([^`]+)`", keep, text)
    text = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", text)
    text = re.sub(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])", r"<em>\1</em>", text)
    text = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r'<a href="\2">\1</a>', text)
    return re.sub(r"\x00(\d+)\x00", lambda m: spans[int(m.group(1))], text)


def _cells(line: str) -> list[str]:
    line = line.strip()
    if line.startswith("|"):
        line = line[1:]
    if line.endswith("|"):
        line = line[:-1]
    return [c.strip() for c in line.split("|")]


def _table(lines: list[str]) -> str:
    head = _cells(lines[0])
    rule = _cells(lines[1])
    right = [c.endswith(":") for c in rule]
    out = ["<table>", "<thead><tr>"]
    for i, c in enumerate(head):
        cls = ' class="num"' if i < len(right) and right[i] else ""
        out.append(f"<th{cls}>{_inline(c)}</th>")
    out.append("</tr></thead><tbody>")
    for line in lines[2:]:
        out.append("<tr>")
        for i, c in enumerate(_cells(line)):
            cls = ' class="num"' if i < len(right) and right[i] else ""
            out.append(f"<td{cls}>{_inline(c)}</td>")
        out.append("</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def markdown_to_html(text: str, image: Callable[[str], bytes] | None = None) -> str:
    """The HTML body of the report's markdown.

    Parameters
    ----------
    text : str
        Markdown (the subset in the module docstring).
    image : callable(src) -> bytes, optional
        PNG bytes of an image path; its result is embedded as a ``data:`` URI.
        Without it (or when it raises ``KeyError``) the path is linked as is.
    """
    lines = html.escape(text, quote=False).splitlines()
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        if not stripped:
            i += 1
            continue
        if stripped.startswith("```"):
            j = i + 1
            while j < len(lines) and not lines[j].strip().startswith("```"):
                j += 1
            out.append("<pre><code>" + "\n".join(lines[i + 1 : j]) + "</code></pre>")
            i = j + 1
            continue
        m = _HEADING.match(stripped)
        if m:
            level, content = len(m.group("level")), m.group("text")
            out.append(f'<h{level} id="{slug(content)}">{_inline(content)}</h{level}>')
            i += 1
            continue
        if stripped == "---":
            out.append("<hr>")
            i += 1
            continue
        m = _IMAGE.match(stripped)
        if m:
            alt, src = m.group("alt"), html.unescape(m.group("src"))
            uri = src
            if image is not None:
                try:
                    uri = "data:image/png;base64," + base64.b64encode(image(src)).decode("ascii")
                except KeyError:
                    pass
            out.append(
                f'<figure><img src="{html.escape(uri)}" alt="{alt}">'
                f"<figcaption>{_inline(alt)}</figcaption></figure>"
            )
            i += 1
            continue
        if stripped.startswith("|") and i + 1 < len(lines) and _TABLE_RULE.match(lines[i + 1]):
            j = i + 2
            while j < len(lines) and lines[j].strip().startswith("|"):
                j += 1
            out.append(_table([s.strip() for s in lines[i:j]]))
            i = j
            continue
        if stripped.startswith("&gt; ") or stripped == "&gt;":
            j = i
            body = []
            while j < len(lines) and lines[j].strip().startswith("&gt;"):
                body.append(lines[j].strip()[4:].strip())
                j += 1
            out.append(f"<blockquote><p>{_inline(' '.join(body))}</p></blockquote>")
            i = j
            continue
        if stripped.startswith("- "):
            j = i
            items: list[str] = []
            while j < len(lines) and (
                lines[j].strip().startswith("- ")
                or (lines[j].startswith("  ") and lines[j].strip() and items)
            ):
                s = lines[j].strip()
                if s.startswith("- "):
                    items.append(s[2:])
                else:
                    items[-1] += " " + s
                j += 1
            out.append("<ul>" + "".join(f"<li>{_inline(t)}</li>" for t in items) + "</ul>")
            i = j
            continue
        j = i
        para = []
        while j < len(lines) and lines[j].strip() and not _starts_block(lines, j):
            para.append(lines[j].strip())
            j += 1
        out.append(f"<p>{_inline(' '.join(para))}</p>")
        i = j
    return "\n".join(out)


def _starts_block(lines: list[str], j: int) -> bool:
    s = lines[j].strip()
    return bool(
        s.startswith(("```", "- ", "&gt;", "|"))
        or _HEADING.match(s)
        or _IMAGE.match(s)
        or s == "---"
    )


def render_page(title: str, body_html: str) -> str:
    """A complete HTML document with the embedded stylesheet."""
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{html.escape(title)}</title>\n<style>{CSS}</style>\n</head>\n<body>\n"
        f"{body_html}\n</body>\n</html>\n"
    )
