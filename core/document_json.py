"""document_json: a source document (the ``*.toon.json`` dict) as text, the way `import` and `edit`
write it: indented JSON with every point on one line, the same bytes for the same document."""
import json
import re


def document_json(document: dict) -> str:
    """The source document as text: one line per point list, stable bytes."""
    text = json.dumps(document, indent=1, allow_nan=False)
    # Collapse [x, y] pairs and [i, j, k] triples onto one line each: a quarter of the size, same data.
    return re.sub(r"\[\s+(-?[\d.e+-]+),\s+(-?[\d.e+-]+)(?:,\s+(-?[\d.e+-]+))?\s+\]",
                  lambda m: "[" + ", ".join(g for g in m.groups() if g is not None) + "]", text) + "\n"
