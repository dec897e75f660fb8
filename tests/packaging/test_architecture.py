"""The house rules, checked on the source: kinds stay in their folders, errors share one base, no stray references.

- Nothing outside ``verify/kinds/`` imports a kind's folder (the registry, ``verify.kinds``, is how
  the rest of the product finds a kind).
- A private module of ``cspace`` (``cspace/_*.py``) is imported only from inside ``cspace``.
- Every exception class the project defines derives from :class:`verify.CagingError`.
- A kind that declares a capability available defines its hook, and the base refuses one it lacks.
- No source comment or docstring names an issue or a file outside the repository.
"""

import ast
import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import pytest

from tests.helpers import REPO

ROOT = REPO
PACKAGES = ("cspace", "conditions", "verify")
KINDS = ("polygon", "four_bar", "n_bar", "string_bodies")


def _sources():
    for package in PACKAGES:
        yield from sorted((ROOT / package).rglob("*.py"))


def _imports(path: Path):
    """Every module name ``path`` imports (absolute imports; the project uses no relative ones)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module
            yield from (f"{node.module}.{a.name}" for a in node.names)


def test_the_sources_are_found():
    assert len(list(_sources())) > 50


def test_no_kind_is_imported_outside_its_folder():
    offenders = []
    for path in _sources():
        rel = path.relative_to(ROOT).as_posix()
        if rel.startswith("verify/kinds/"):
            continue
        for name in _imports(path):
            if any(name == f"verify.kinds.{k}" or name.startswith(f"verify.kinds.{k}.") for k in KINDS):
                offenders.append(f"{rel}: {name}")
    assert not offenders, offenders


def test_private_cspace_modules_are_imported_only_inside_cspace():
    offenders = []
    for path in _sources():
        rel = path.relative_to(ROOT).as_posix()
        if rel.startswith("cspace/"):
            continue
        for name in _imports(path):
            if re.match(r"cspace\._", name):
                offenders.append(f"{rel}: {name}")
    assert not offenders, offenders


def _modules():
    for package in PACKAGES:
        pkg = importlib.import_module(package)
        yield pkg
        for info in pkgutil.walk_packages(pkg.__path__, prefix=f"{package}."):
            if info.name.endswith("__main__"):
                continue
            yield importlib.import_module(info.name)


def test_every_exception_of_the_project_derives_from_caging_error():
    from verify import CagingError

    found = {}
    for module in _modules():
        for name, obj in vars(module).items():
            if inspect.isclass(obj) and issubclass(obj, BaseException) and obj.__module__ == module.__name__:
                found[f"{module.__name__}.{name}"] = obj
    # ScenarioError, StudyError, GridTooLargeError, OutlineError, GeometryError, CapabilityError, ...
    assert len(found) >= 7, sorted(found)
    assert all(issubclass(cls, CagingError) for cls in found.values()), sorted(
        n for n, c in found.items() if not issubclass(c, CagingError)
    )


def test_a_kind_declaring_a_capability_defines_its_hook():
    from verify.interface import AVAILABLE, Capabilities, Verifier

    with pytest.raises(TypeError, match="escape_energy available but does not define _escape_energy"):
        type(
            "Half",
            (Verifier,),
            {
                "kind": "half",
                "method": "m",
                "labels": {},
                "capabilities": Capabilities(escape_energy=AVAILABLE),
                "_check": lambda self, d, budget, keys=None: None,
            },
        )


def test_the_base_refuses_a_capability_with_the_kind_s_reason():
    from verify.interface import CapabilityError, verifier_for
    from verify.scenario import load_scenario

    v = verifier_for(load_scenario("four-bar"))
    assert not v.capabilities.pose_tolerance and v.capabilities.plot
    with pytest.raises(CapabilityError, match="pose tolerance is not available for 'four-bar' .four_bar.: the loop"):
        v.pose_tolerance(None)
    assert set(verifier_for(load_scenario("cross")).capabilities.available()) == {
        "plot",
        "escape_energy",
        "robust_grasp",
        "pose_tolerance",
        "ompl_escape",
    }


@pytest.mark.parametrize("pattern", [r"\bissues? ?#?\d+", r"shared/", r"PAPER-NOTES"])
def test_no_reference_to_an_issue_or_a_file_outside_the_repository(pattern):
    offenders = []
    for path in list(_sources()) + sorted((ROOT / "benchmarks").glob("*.py")) + sorted((ROOT / "tests").rglob("*.py")):
        if path == Path(__file__).resolve():
            continue
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if re.search(pattern, line, flags=re.IGNORECASE):
                offenders.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not offenders, offenders
