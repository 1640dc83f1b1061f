"""Notebooks are committed without outputs: the committed files are clean, and the git filter
that ``./run.sh`` installs strips a notebook saved with outputs when it is added."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import nbformat
import pytest

from flyingbelt.nbstrip import strip_notebook, strip_text

ROOT = Path(__file__).resolve().parents[1]
HAS_GIT = shutil.which("git") is not None


def _git(*args: str, cwd: Path) -> str:
    return subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True,
                          text=True, encoding="utf-8").stdout


def _in_git_checkout() -> bool:
    if not HAS_GIT:
        return False
    r = subprocess.run(["git", "rev-parse", "--is-inside-work-tree"], cwd=ROOT,
                       capture_output=True, text=True)
    return r.returncode == 0 and r.stdout.strip() == "true"


def committed_notebooks() -> dict[str, str]:
    """Path → text of every notebook as git stores it (the index: what the next commit holds),
    or as the files are when this is not a git checkout."""
    if _in_git_checkout():
        paths = _git("ls-files", "--", "*.ipynb", cwd=ROOT).split()
        return {p: _git("show", f":{p}", cwd=ROOT) for p in paths}
    return {str(p.relative_to(ROOT)): p.read_text(encoding="utf-8")
            for p in sorted(ROOT.glob("notebooks/*.ipynb"))}


FIX = ("run ./run.sh once (it configures git's nbstrip filter), then "
       "`git add --renormalize notebooks/`")


def test_committed_notebooks_have_no_outputs():
    notebooks = committed_notebooks()
    assert any(p.endswith("04_shaper_tuning.ipynb") for p in notebooks), sorted(notebooks)
    for path, text in notebooks.items():
        nb = json.loads(text)
        for i, cell in enumerate(nb["cells"]):
            if cell["cell_type"] == "code":
                assert cell["outputs"] == [], f"{path}: cell {i} has outputs; {FIX}"
                assert cell["execution_count"] is None, \
                    f"{path}: cell {i} has an execution count; {FIX}"
        assert "widgets" not in nb["metadata"], f"{path}: saved widget state; {FIX}"
        assert strip_text(text) == text, f"{path}: not in the stripped layout; {FIX}"


def _dirty_notebook() -> nbformat.NotebookNode:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nb.metadata["widgets"] = {"application/vnd.jupyter.widget-state+json": {"state": {}}}
    nb.metadata["language_info"] = {"name": "python", "version": "3.11.2"}
    code = nbformat.v4.new_code_cell("print('hi')  # ω", execution_count=7,
                                     metadata={"tags": ["keep"], "scrolled": True,
                                               "execution": {"iopub.status.busy": "now"}})
    code.outputs = [nbformat.v4.new_output("stream", text="hi\n"),
                    nbformat.v4.new_output("display_data", data={"image/png": "iVBOR"})]
    nb.cells = [nbformat.v4.new_markdown_cell("# title"), code]
    return nb


def test_strip_removes_what_a_session_adds_and_keeps_what_the_author_wrote():
    nb = _dirty_notebook()
    clean = strip_notebook(json.loads(nbformat.writes(nb)))
    nbformat.validate(nbformat.from_dict(clean))
    code = clean["cells"][1]
    assert code["outputs"] == [] and code["execution_count"] is None
    assert code["metadata"] == {"tags": ["keep"]}
    assert "".join(code["source"]) == nb.cells[1].source and code["id"] == nb.cells[1].id
    assert clean["cells"][0] == json.loads(nbformat.writes(nb))["cells"][0]
    assert set(clean["metadata"]) == {"kernelspec"}
    # the input is not modified, and stripping twice changes nothing
    assert nb.cells[1].outputs and nb.cells[1].execution_count == 7
    once = strip_text(nbformat.writes(nb))
    assert strip_text(once) == once


@pytest.mark.parametrize("text", [
    "<<<<<<< HEAD\n{\"cells\": []}\n=======\n{}\n>>>>>>> other\n",  # a merge conflict
    "[1, 2, 3]\n",
    '{"cells": [1, 2]}',  # cells of the wrong shape
    "",
])
def test_what_is_not_a_notebook_passes_through_unchanged(text):
    assert strip_text(text) == text


def _run_sh_filter_command() -> str:
    """The clean command ./run.sh configures (so the test checks what users get)."""
    m = re.search(r'^nbstrip="([^"]+)"$', (ROOT / "run.sh").read_text(), re.MULTILINE)
    assert m, "run.sh no longer configures the nbstrip filter"
    assert 'git config filter.nbstrip.clean "$nbstrip"' in (ROOT / "run.sh").read_text()
    return m.group(1)


@pytest.mark.skipif(not HAS_GIT, reason="needs git")
def test_git_stores_a_notebook_saved_with_outputs_without_them(tmp_path):
    assert re.search(r"^\*\.ipynb\s+filter=nbstrip\s*$",
                     (ROOT / ".gitattributes").read_text(), re.MULTILINE)
    repo = tmp_path / "clone"
    (repo / "flyingbelt").mkdir(parents=True)
    shutil.copy(ROOT / ".gitattributes", repo)
    shutil.copy(ROOT / "flyingbelt" / "nbstrip.py", repo / "flyingbelt")
    (repo / "notebooks").mkdir()
    saved = nbformat.writes(_dirty_notebook())
    (repo / "notebooks" / "x.ipynb").write_text(saved, encoding="utf-8")
    _git("init", "-q", cwd=repo)
    _git("config", "filter.nbstrip.clean", _run_sh_filter_command(), cwd=repo)
    _git("add", ".", cwd=repo)
    _git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "x", cwd=repo)

    stored = json.loads(_git("show", "HEAD:notebooks/x.ipynb", cwd=repo))
    assert stored["cells"][1]["outputs"] == [] and stored["cells"][1]["execution_count"] is None
    assert "".join(stored["cells"][1]["source"]) == "print('hi')  # ω"
    # the engineer's working copy keeps its outputs, and git sees nothing to commit
    assert (repo / "notebooks" / "x.ipynb").read_text(encoding="utf-8") == saved
    assert _git("status", "--porcelain", cwd=repo) == ""


ISSUE_REFERENCE = re.compile(r"\bissues?\s*#?\s*\d+|(?<![\w&/])#\d+\b", re.IGNORECASE)


def test_notebook_text_speaks_to_users_not_to_the_tracker():
    for path, text in committed_notebooks().items():
        for i, cell in enumerate(json.loads(text)["cells"]):
            source = "".join(cell["source"])
            if cell["cell_type"] == "code":  # comments and strings only matter in prose
                source = "\n".join(line.split("#", 1)[1] for line in source.splitlines()
                                   if "#" in line)
            m = ISSUE_REFERENCE.search(source)
            assert m is None, f"{path}: cell {i} refers to {m.group(0)!r}; say what it means"
