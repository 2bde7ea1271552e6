"""report.md: the document as GitHub-flavoured Markdown (tables and text; images are named, not embedded,
since a CI log or a pull-request comment cannot show a file from the runner)."""

from __future__ import annotations

from bench.reporting.document import AnimatedImage, Block, Bullets, Document, Image, Table, Text


def _cell(text: str) -> str:
    return text.replace("\\", "\\\\").replace("|", "\\|").replace("\n", " ") or " "


def table_markdown(table: Table) -> str:
    lines = [
        "| " + " | ".join(_cell(c) for c in table.columns) + " |",
        "|" + "|".join(" --- " for _ in table.columns) + "|",
    ]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in table.rows]
    if table.legend:
        lines += ["", f"_{table.legend}_"]
    return "\n".join(lines)


def _block(block: Block) -> str | None:
    if isinstance(block, Text):
        return f"**{block.text}**" if block.warning else block.text
    if isinstance(block, Bullets):
        return "\n".join(f"- {item}" for item in block.items)
    if isinstance(block, Table):
        return table_markdown(block)
    if isinstance(block, Image):
        return f"_Figure (in report.html): {block.alt}._"
    if isinstance(block, AnimatedImage):
        return f"_Animation: [{block.alt}]({block.file})._"
    raise TypeError(f"unknown block {type(block).__name__}")


def render_markdown(doc: Document) -> str:
    parts = [f"# {doc.title}", *(b for b in map(_block, doc.intro) if b)]
    for section in doc.sections:
        parts.append(f"{'#' * section.level} {section.title}")
        parts += [b for b in map(_block, section.blocks) if b]
    return "\n\n".join(parts) + "\n"
