"""Small helpers to build self-contained HTML pages: no network needed to open them.

A page made with these helpers carries everything inline: its CSS in a ``<style>``
element, its images as ``data:`` URIs, its (optional) script in a ``<script>`` element.
``missionkit report`` builds one run's page with them and a campaign report can build
its own the same way::

    body = heading("Run 3") + table(["name", "value"], [["seed", 3]]) + figure(png, "track")
    Path("page.html").write_text(page("Run 3", body), encoding="utf-8")

:func:`external_urls` finds any reference that would need the network (or another
file), so a writer or a test can check a page really stands alone.
"""

from __future__ import annotations

import base64
import html
import math
import re
from collections.abc import Iterable, Sequence
from pathlib import Path

__all__ = [
    "DEFAULT_CSS",
    "IMAGE_COUNT_SCRIPT",
    "data_uri",
    "escape",
    "external_urls",
    "figure",
    "format_value",
    "heading",
    "key_value_table",
    "page",
    "paragraph",
    "png_data_uri",
    "scroll_box",
    "table",
]

#: Plain, print-friendly styling; no web fonts (system font stack only).
DEFAULT_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif;
       margin: 1.5em auto; max-width: 1100px; padding: 0 1em; color: #1b1b1b;
       background: #fff; line-height: 1.4; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; }
h2 { font-size: 1.2em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
p.note { color: #555; font-size: 0.9em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.92em; }
caption { text-align: left; font-weight: 600; padding-bottom: 0.3em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left;
         vertical-align: top; }
th { background: #eef1f4; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.bad td { background: #fde8e8; }
tr.good td { background: #e8f6ea; }
figure { margin: 1em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
.pass { color: #136f2b; font-weight: 600; }
div.scroll { overflow: auto; width: fit-content; max-width: 100%; max-height: 36em;
             margin: 0.6em 0; border: 1px solid #ccc; box-sizing: border-box; }
div.scroll table { margin: 0; }
div.scroll thead th { position: sticky; top: 0; box-shadow: 0 1px 0 #bbb; }
.fail { color: #a31515; font-weight: 600; }
"""

#: Inline script: once the page has loaded, ``<body data-images="N" data-images-total="M">``
#: says how many ``<img>`` elements decoded (``naturalWidth > 0``) out of how many, so a
#: headless browser's dumped DOM shows whether every image rendered.
IMAGE_COUNT_SCRIPT = """
window.addEventListener("load", function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (im) { return im.complete && im.naturalWidth > 0; });
  document.body.dataset.images = String(ok.length);
  document.body.dataset.imagesTotal = String(imgs.length);
});
"""

_URL_ATTR = re.compile(r"""\b(?:src|href|srcset|action|poster|data)\s*=\s*(["']?)([^"'\s>]*)\1""",
                       re.IGNORECASE)
_CSS_URL = re.compile(r"""url\(\s*(["']?)([^"')]*)\1\s*\)|@import\s+(["'])([^"']*)\3""",
                      re.IGNORECASE)
_BARE_URL = re.compile(r"""\b(?:https?|ftp|wss?)://[^\s"'<>)]+""", re.IGNORECASE)
_DATA_URI = re.compile(r"""data:[^"'\s)>]*""", re.IGNORECASE)


def escape(text: object) -> str:
    """``text`` as HTML text (``&``, ``<``, ``>`` and quotes escaped)."""
    return html.escape(str(text), quote=True)


def format_value(value: object, digits: int = 3) -> str:
    """A table cell's text: floats rounded to ``digits`` decimals, None and NaN as ``n/a``.

    Args:
        value: Any value; bools print as ``yes``/``no``.
        digits: Decimals kept for floats.
    """
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if math.isnan(value):
            return "n/a"
        return f"{value:.{digits}f}"
    return str(value)


def data_uri(data: bytes, mime: str) -> str:
    """A ``data:`` URI holding ``data`` (base64) of media type ``mime``."""
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def png_data_uri(png: bytes | str | Path) -> str:
    """A ``data:image/png`` URI of a PNG given as bytes or as a file path.

    Raises:
        ValueError: The bytes are not a PNG.
        OSError: The file cannot be read.
    """
    data = png if isinstance(png, bytes) else Path(png).read_bytes()
    if not data.startswith(b"\x89PNG\r\n\x1a\n"):
        name = "data" if isinstance(png, bytes) else str(png)
        raise ValueError(f"{name}: not a PNG image")
    return data_uri(data, "image/png")


def heading(text: str, level: int = 2, anchor: str | None = None) -> str:
    """An ``<hN>`` heading (``level`` 1-6), with an ``id`` when ``anchor`` is given."""
    if not 1 <= level <= 6:
        raise ValueError(f"heading level must be 1-6, got {level}")
    ident = f' id="{escape(anchor)}"' if anchor else ""
    return f"<h{level}{ident}>{escape(text)}</h{level}>\n"


def paragraph(text: str, css_class: str | None = None) -> str:
    """A ``<p>`` of escaped text, with a class (``note`` is small grey text)."""
    cls = f' class="{escape(css_class)}"' if css_class else ""
    return f"<p{cls}>{escape(text)}</p>\n"


def _cell(value: object, tag: str) -> str:
    num = isinstance(value, int | float) and not isinstance(value, bool)
    cls = ' class="num"' if num and tag == "td" else ""
    return f"<{tag}{cls}>{escape(format_value(value))}</{tag}>"


def table(
    header: Sequence[str],
    rows: Iterable[Sequence[object]],
    caption: str | None = None,
    row_classes: Sequence[str | None] | None = None,
) -> str:
    """An HTML table: one header row, then one row per item of ``rows``.

    Cells go through :func:`format_value` and are escaped; numbers are right-aligned.

    Args:
        header: Column titles.
        rows: Cell values, each row as long as ``header``.
        caption: Optional caption above the table.
        row_classes: Optional CSS class per row (``good``, ``bad`` or None).

    Raises:
        ValueError: A row has the wrong number of cells.
    """
    out = ["<table>"]
    if caption:
        out.append(f"<caption>{escape(caption)}</caption>")
    out.append("<thead><tr>" + "".join(_cell(h, "th") for h in header) + "</tr></thead>")
    out.append("<tbody>")
    for i, row in enumerate(rows):
        if len(row) != len(header):
            raise ValueError(f"table row {i}: {len(row)} cells, the header has {len(header)}")
        cls = row_classes[i] if row_classes is not None and i < len(row_classes) else None
        attr = f' class="{escape(cls)}"' if cls else ""
        out.append(f"<tr{attr}>" + "".join(_cell(v, "td") for v in row) + "</tr>")
    out.append("</tbody></table>\n")
    return "\n".join(out)


def scroll_box(inner: str) -> str:
    """``inner`` (a wide or long table) in a box that scrolls on its own, page width at most.

    The box is as wide as the page allows and at most about 36 lines high; the table's
    header row stays in view while it scrolls.
    """
    return f'<div class="scroll">\n{inner}</div>\n'


def key_value_table(items: Iterable[tuple[str, object]], caption: str | None = None) -> str:
    """A two-column table (``name``, ``value``) of ``items``."""
    return table(["name", "value"], [list(kv) for kv in items], caption=caption)


def figure(png: bytes | str | Path, alt: str, caption: str | None = None) -> str:
    """A ``<figure>`` with the PNG embedded as a data URI and an optional caption."""
    cap = f"<figcaption>{escape(caption)}</figcaption>" if caption else ""
    return f'<figure><img src="{png_data_uri(png)}" alt="{escape(alt)}">{cap}</figure>\n'


def page(title: str, body: str, css: str = DEFAULT_CSS, script: str | None = None) -> str:
    """A complete HTML5 document: ``title``, inline ``css``, ``body`` and an inline ``script``.

    Args:
        title: Text of ``<title>`` (escaped).
        body: HTML of the body (not escaped: build it with the helpers above).
        css: Style sheet put inline in ``<head>``.
        script: JavaScript put inline at the end of the body, or None.
    """
    js = f"<script>{script}</script>\n" if script else ""
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
        f"<title>{escape(title)}</title>\n<style>{css}</style>\n</head>\n"
        f"<body>\n{body}{js}</body>\n</html>\n"
    )


def external_urls(document: str) -> list[str]:
    """References in ``document`` that would load something from outside the page.

    Every ``src``/``href``/``srcset``/``action``/``poster``/``data`` attribute value and
    CSS ``url(...)``/``@import`` target that is not a ``data:`` URI or an in-page
    ``#anchor``, and any bare ``http(s)://``, ``ftp://`` or ``ws(s)://`` URL in the text.
    An empty list means the page stands alone.
    """
    # Base64 payloads can spell anything ("+src=..."): blank them out first.
    document = _DATA_URI.sub("data:", document)
    found: list[str] = []
    for m in _URL_ATTR.finditer(document):
        value = m.group(2)
        if value and not value.lower().startswith("data:") and not value.startswith("#"):
            found.append(value)
    for m in _CSS_URL.finditer(document):
        value = m.group(2) or m.group(4) or ""
        if not value.lower().startswith("data:"):
            found.append(value)
    found.extend(m.group(0) for m in _BARE_URL.finditer(document))
    return found
