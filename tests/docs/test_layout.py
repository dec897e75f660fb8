"""docs/layout.md against the tree: every module of cspace/, conditions/, verify/ named, and nothing that is not there.

The page's code block is read by the convention the page states: one name per line, first on the line; a
name ending in ``/`` is a folder (for a package, its line stands for its ``__init__.py``), a name ending in
``.py`` a module of the folder above it; each level of folders is indented by two more spaces.
"""

import re

import pytest

from tests.helpers import REPO

PACKAGES = ("cspace", "conditions", "verify")


def layout_names(text: str) -> list[tuple[int, str]]:
    """``(line number, path)`` of every name in the first code block of ``text``, paths from the repository root.

    Folders' paths end in ``/``. Raises AssertionError on a line that breaks the convention.
    """
    block = re.search(r"^```\n(.*?)^```$", text, re.S | re.M)
    assert block, "no code block"
    first = text[: block.start(1)].count("\n") + 1
    folders: list[str] = []  # the enclosing folders, one per level of indentation
    names = []
    for n, line in enumerate(block.group(1).splitlines(), first):
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip(" "))
        level = indent // 2
        assert indent % 2 == 0 and level <= len(folders), (
            f"line {n}: {line.strip()!r} is indented {indent} spaces, under {''.join(folders) or 'nothing'}"
        )
        name = line.split()[0]
        assert name.endswith(("/", ".py")), f"line {n}: {name!r} is neither a folder/ nor a module.py"
        assert "/" not in name.rstrip("/"), f"line {n}: {name!r}: one folder or module a line, under the one above"
        folders = folders[:level]
        names.append((n, "".join(folders) + name))
        if name.endswith("/"):
            folders.append(name)
    return names


def test_the_convention_is_read_exactly():
    text = (
        "intro\n```\na/          package a\n  b.py      a module\n  c/        a folder\n    d.py    its module\n"
        "  e.py      back in a\nf/          another\n```\n"
    )
    assert layout_names(text) == [(3, "a/"), (4, "a/b.py"), (5, "a/c/"), (6, "a/c/d.py"), (7, "a/e.py"), (8, "f/")]
    for bad, why in [
        ("a/\n    b.py x\n", "indented 4 spaces"),
        ("a/\n b.py x\n", "indented 1 spaces"),
        ("a/ x\n  continued here\n", "neither a folder"),
        ("a/b.py x\n", "one folder or module a line"),
    ]:
        with pytest.raises(AssertionError, match=why):
            layout_names(f"```\n{bad}```\n")


NAMES = layout_names((REPO / "docs" / "layout.md").read_text())
NAMED = {path for _, path in NAMES}


def test_every_name_once():
    seen = [path for _, path in NAMES]
    assert len(seen) == len(set(seen)), sorted({p for p in seen if seen.count(p) > 1})


def test_every_named_path_exists():
    missing = [
        f"line {n}: {path}"
        for n, path in NAMES
        if not (REPO / path).exists() or (REPO / path).is_dir() != path.endswith("/")
    ]
    assert not missing, "docs/layout.md names what the tree does not hold:\n" + "\n".join(missing)


def test_every_module_of_the_packages_is_named():
    """Each ``.py`` file: on its own line, or (an ``__init__.py``) by its package's folder line."""
    modules = {
        p.relative_to(REPO).as_posix()
        for pkg in PACKAGES
        for p in (REPO / pkg).rglob("*.py")
        if "__pycache__" not in p.parts
    }
    assert "cspace/clearance.py" in modules and "verify/kinds/__init__.py" in modules
    named = {p for p in NAMED if p.endswith(".py")}
    named |= {p + "__init__.py" for p in NAMED if p.endswith("/") and (REPO / p / "__init__.py").is_file()}
    unnamed = sorted(m for m in modules - named)
    assert not unnamed, "docs/layout.md does not name these modules (one line each):\n" + "\n".join(unnamed)
    assert not {p for p in named if p.startswith(tuple(f"{pkg}/" for pkg in PACKAGES))} - modules


def test_every_folder_of_the_tests_is_named():
    folders = {
        p.relative_to(REPO).as_posix() + "/"
        for p in (REPO / "tests").rglob("*")
        if p.is_dir() and "__pycache__" not in p.parts
    }
    assert "tests/verify/kinds/polygon/" in folders
    unnamed = sorted(folders - NAMED)
    assert not unnamed, "docs/layout.md does not name these folders of tests/:\n" + "\n".join(unnamed)
