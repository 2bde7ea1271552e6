"""report.html: one self-contained file (inline style, every image a data: URI; no script, no network)."""

from __future__ import annotations

import base64
from html import escape

from bench.reporting.document import AnimatedImage, Block, Bullets, Document, Image, Table, Text

STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto; max-width: 1200px;
       padding: 0 1em; color: #222; line-height: 1.4; }
h1 { border-bottom: 2px solid #ccc; padding-bottom: .2em; }
h2 { border-bottom: 1px solid #ddd; margin-top: 2em; }
nav ul { columns: 3; }
table { border-collapse: collapse; margin: .6em 0; font-size: 0.88em; }
th, td { border: 1px solid #ccc; padding: .25em .5em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
tbody tr:nth-child(even) { background: #fafafa; }
td.bad { color: #a00; font-weight: 600; }
p.warning { background: #fff1f0; border-left: 4px solid #c00; padding: .4em .8em; }
p.legend { font-size: 0.85em; color: #555; }
figure { margin: 1em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #444; }
"""
_BAD_WORDS = ("FAILED", "CRASHED", "DIVERGED", "SKIPPED", "failed", "crashed", "diverged")


def _cell(text: str, header: bool = False) -> str:
    tag = "th" if header else "td"
    bad = not header and any(word in text for word in _BAD_WORDS)
    attribute = ' class="bad"' if bad else ""
    return f"<{tag}{attribute}>{escape(text)}</{tag}>"


def table_html(table: Table) -> str:
    head = "<tr>" + "".join(_cell(c, header=True) for c in table.columns) + "</tr>"
    body = "\n".join("<tr>" + "".join(_cell(c) for c in row) + "</tr>" for row in table.rows)
    legend = f'\n<p class="legend">{escape(table.legend)}</p>' if table.legend else ""
    return f"<table>\n<thead>{head}</thead>\n<tbody>\n{body}\n</tbody>\n</table>{legend}"


def image_html(image: Image) -> str:
    data = base64.b64encode(image.png).decode("ascii")
    caption = f"<figcaption>{escape(image.caption)}</figcaption>" if image.caption else ""
    return f'<figure><img alt="{escape(image.alt)}" src="data:image/png;base64,{data}">{caption}</figure>'


def animation_html(animation: AnimatedImage) -> str:
    data = base64.b64encode(animation.gif).decode("ascii")
    caption = f"<figcaption>{escape(animation.caption)}</figcaption>" if animation.caption else ""
    return f'<figure><img alt="{escape(animation.alt)}" src="data:image/gif;base64,{data}">{caption}</figure>'


def _block(block: Block) -> str:
    if isinstance(block, Text):
        return f'<p class="warning">{escape(block.text)}</p>' if block.warning else f"<p>{escape(block.text)}</p>"
    if isinstance(block, Bullets):
        return "<ul>" + "".join(f"<li>{escape(item)}</li>" for item in block.items) + "</ul>"
    if isinstance(block, Table):
        return table_html(block)
    if isinstance(block, Image):
        return image_html(block)
    if isinstance(block, AnimatedImage):
        return animation_html(block)
    raise TypeError(f"unknown block {type(block).__name__}")


def render_html(doc: Document) -> str:
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        '<head><meta charset="utf-8">',
        f"<title>{escape(doc.title)}</title>",
        f"<style>{STYLE}</style></head>",
        "<body>",
        f"<h1>{escape(doc.title)}</h1>",
        *map(_block, doc.intro),
    ]
    toc = "".join(f'<li><a href="#{escape(s.anchor)}">{escape(s.title)}</a></li>' for s in doc.sections if s.level == 2)
    parts.append(f"<nav><ul>{toc}</ul></nav>")
    for section in doc.sections:
        level = section.level
        parts.append(f'<h{level} id="{escape(section.anchor)}">{escape(section.title)}</h{level}>')
        parts += map(_block, section.blocks)
    parts += ["</body>", "</html>"]
    return "\n".join(parts) + "\n"
