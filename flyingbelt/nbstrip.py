"""Strip a notebook's outputs, execution counts and per-session metadata: git's clean filter.

The repository commits notebooks without outputs. ``.gitattributes`` sends every ``*.ipynb``
through the filter ``nbstrip``, and ``./run.sh`` configures it in the clone
(``git config filter.nbstrip.clean "python3 flyingbelt/nbstrip.py"``): what git stores is the
stripped notebook, while the working copy keeps its outputs for the engineer who ran it.
``tests/test_notebooks_clean.py`` fails if a committed notebook has outputs anyway (a clone
where the filter was never configured).

Run as a script (stdin → stdout) it imports nothing but the standard library, so git pays
only the interpreter's start-up. Text that is not a notebook (a merge conflict, a half-written
file) passes through unchanged: a clean filter must never lose what it was given.
"""

from __future__ import annotations

import json
import sys

#: Notebook-level metadata written by a session, not by the author.
SESSION_METADATA = ("widgets", "signature", "language_info")
#: Cell-level metadata written by a session (timings, scroll state).
SESSION_CELL_METADATA = ("execution", "ExecuteTime", "collapsed", "scrolled")


def strip_notebook(nb: dict) -> dict:
    """The notebook without outputs, execution counts and session metadata (a new dict)."""
    out = dict(nb)
    out["metadata"] = {k: v for k, v in nb.get("metadata", {}).items()
                       if k not in SESSION_METADATA}
    cells = []
    for cell in nb.get("cells", []):
        c = dict(cell)
        c["metadata"] = {k: v for k, v in cell.get("metadata", {}).items()
                         if k not in SESSION_CELL_METADATA}
        if c.get("cell_type") == "code":
            c["outputs"] = []
            c["execution_count"] = None
        cells.append(c)
    out["cells"] = cells
    return out


def dumps(nb: dict) -> str:
    """nbformat's own layout (indent 1, sorted keys, UTF-8, final newline): stripping a
    committed notebook gives back its exact bytes."""
    return json.dumps(nb, indent=1, sort_keys=True, ensure_ascii=False) + "\n"


def strip_text(text: str) -> str:
    """``text`` stripped if it is a notebook (JSON with ``cells``), else ``text`` unchanged."""
    try:
        nb = json.loads(text)
    except ValueError:
        return text
    if not isinstance(nb, dict) or not isinstance(nb.get("cells"), list):
        return text
    try:
        return dumps(strip_notebook(nb))
    except (TypeError, ValueError, AttributeError):  # cells or metadata of the wrong shape
        return text


def main() -> int:
    data = sys.stdin.buffer.read()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        sys.stdout.buffer.write(data)
        return 0
    sys.stdout.buffer.write(strip_text(text).encode("utf-8"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
