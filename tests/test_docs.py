"""The docs describe the repository as it is: every file path they name exists, every module in
README's module table imports, and nothing cites a file outside the repository."""

import importlib
import pathlib
import re

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
DOCS = sorted((REPO / "docs").glob("*.md")) + [REPO / "README.md"]
PATH = re.compile(r"`([\w.*-]+/[\w./*-]+\.(?:py|yaml|md|urdf|json))`")


def _exists(path: str) -> bool:
    return any(list(base.glob(path)) for base in (REPO, REPO / "wheelchair_gym"))


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_path_named_in_the_docs_exists(doc):
    missing = [p for p in PATH.findall(doc.read_text()) if not _exists(p)]
    assert not missing, f"{doc.name} names paths that do not exist: {missing}"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_docs_cite_nothing_outside_the_repository(doc):
    text = doc.read_text()
    assert not re.search(r"DESIGN\.md|\.\./shared", text)  # developer notes outside the repo
    assert not re.search(r"\b[Ii]ssue \d+", text)


def test_readme_module_table_names_importable_modules():
    text = (REPO / "README.md").read_text()
    table = text[text.index("| module | what it holds |") :].split("\n\n")[0]
    names = re.findall(r"^\| `([\w.]+)`(?:, `([\w.]+)`)?", table, flags=re.M)
    modules = [n for pair in names for n in pair if n]
    assert len(modules) > 20
    for name in modules:
        importlib.import_module(f"wheelchair_gym.{name}")
