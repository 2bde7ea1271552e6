"""The report as plain data (sections of text, tables and images), rendered alike to HTML and Markdown."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Text:
    """A paragraph; `warning` ones are highlighted (failed runs, missing traces)."""

    text: str
    warning: bool = False


@dataclass(frozen=True)
class Bullets:
    items: tuple[str, ...]


@dataclass(frozen=True)
class Table:
    """Cells are preformatted strings; `legend` explains the columns below the table."""

    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    legend: str = ""


@dataclass(frozen=True)
class Image:
    """A PNG, embedded in the HTML; Markdown names it only (a CI log cannot show it)."""

    png: bytes
    alt: str
    caption: str = ""


@dataclass(frozen=True)
class AnimatedImage:
    """An animated GIF (`report --animate`: a replay of a scenario's runs), embedded in the HTML; Markdown links
    `file`, written beside the report."""

    gif: bytes
    alt: str
    file: str  # relative to the report's directory
    caption: str = ""


Block = Text | Bullets | Table | Image | AnimatedImage


@dataclass
class Section:
    title: str
    anchor: str
    blocks: list[Block] = field(default_factory=list)
    level: int = 2


@dataclass
class Document:
    title: str
    intro: list[Block]
    sections: list[Section]
