"""What a user expects of the package: --version, LICENSE, CITATION.cff, make targets, used dependencies, exit gates."""

import re
import tomllib

import pytest

from tests.helpers import REPO
from verify.cli import main

PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())
FAST = ["--resolution", "2", "--angle-resolution", "5"]


def test_version(capsys):
    from verify import __version__

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"caging-verify {__version__}"
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"]["attr"] == "verify._version.__version__"


def test_license_matches_pyproject():
    assert PYPROJECT["project"]["license"]["text"] == "MIT"
    assert (REPO / "LICENSE").read_text().startswith("MIT License")


def test_citation_cites_paper_and_tool():
    text = (REPO / "CITATION.cff").read_text()
    assert "cff-version: 1.2.0" in text and "type: software" in text
    assert "Caging-based grasping of deformable objects for geometry-based robotic manipulation" in text
    assert "10.1186/s40648-019-0131-4" in text
    from verify import __version__

    assert f"version: {__version__}" in text


def test_make_demo_installs_only_the_package():
    make = (REPO / "Makefile").read_text()
    demo_stamp = re.search(r"^\$\(VENV\)/\.installed-demo:.*\n\t(.*)\n", make, re.M).group(1)
    assert "-e ." in demo_stamp and "[test]" not in demo_stamp
    assert re.search(r"^demo: \$\(VENV\)/\.installed-demo", make, re.M)
    assert re.search(r"^test: \$\(VENV\)/\.installed-test", make, re.M)
    assert "$(PYTHON) -m venv $(VENV)" in make  # both create .venv by themselves


_IMPORT_NAMES = {"scikit-image": "skimage"}


@pytest.mark.parametrize("requirement", PYPROJECT["project"]["dependencies"])
def test_every_dependency_is_imported(requirement):
    name = re.split(r"[<>=!~\[ ]", requirement)[0]
    module = _IMPORT_NAMES.get(name, name)
    pattern = re.compile(rf"^\s*(import|from) {re.escape(module)}\b", re.M)
    sources = [p for d in ("cspace", "conditions", "verify") for p in (REPO / d).rglob("*.py")]
    assert any(pattern.search(p.read_text()) for p in sources), f"{name} is declared but no module imports it"


def test_fail_unless_proven_check(capsys):
    assert main(["check", "disc-3f", "--d", "20", *FAST]) == 0
    assert main(["check", "disc-3f", "--d", "20", *FAST, "--fail-unless-proven"]) == 1
    assert "grasp is refuted at r_d = 20 mm" in capsys.readouterr().err
    assert main(["check", "disc-3f", "--d", "20", *FAST, "--fail-unless-proven=bogus"]) == 2
    assert "not a verdict of this scenario" in capsys.readouterr().err


def test_fail_unless_proven_sweep(capsys):
    args = ["sweep", "disc-3f", "--from", "20", "--to", "21", "--step", "1", *FAST, "--json"]
    assert main(args) == 0
    assert main([*args, "--fail-unless-proven"]) == 1
    assert "proven at no setting" in capsys.readouterr().err


def test_api_names_stay_functions_once_every_module_is_loaded():
    # A submodule named like an API function would replace it on the package (verify.sweep was one).
    import pkgutil

    import verify

    for m in pkgutil.walk_packages(verify.__path__, "verify."):
        if not m.name.endswith("__main__"):  # that one runs the command line
            __import__(m.name)
    from verify import check, sweep

    assert callable(check) and callable(sweep) and check.__module__ == sweep.__module__ == "verify.api"
