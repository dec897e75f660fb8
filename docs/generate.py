"""Regenerate every example output shown in README.md and docs/*.md, and render the notebooks (``make docs``).

An output block in a Markdown file is written as::

    <!-- output: caging-verify check cross --d 60 --resolution 1 --angle-resolution 1 -->
    ```
    ...what the command prints...
    ```
    <!-- end output -->

``python docs/generate.py`` runs each marked command (``caging-verify`` is this checkout's
``python -m verify``, run from the repository root) and writes its standard output between the
markers. ``python docs/generate.py --notebooks`` also executes ``benchmarks/*.ipynb`` and writes each
one with its outputs to ``docs/notebooks/<name>.md`` (figures beside it as PNG), so that their tables
and figures can be read without running them; the notebooks themselves are stored without outputs.
tests/docs/test_docs.py re-runs every marked command and fails when the shown output is not what the
command prints now, timings aside (:func:`normalize`).
"""

from __future__ import annotations

import base64
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_DIR = ROOT / "docs" / "notebooks"

#: a marked block: the command, then the shown output in a fenced block.
BLOCK = re.compile(r"(<!-- output: (?P<command>[^\n]*?) -->\n)(?P<body>.*?)(<!-- end output -->)", re.S)

_SECONDS = re.compile(r"\b\d+(?:\.\d+)?(?= s\b)")
_JSON_SECONDS = re.compile(r'("seconds": )-?\d+(?:\.\d+)?(?:e-?\d+)?')


def markdown_files() -> list[Path]:
    """README.md and docs/*.md (not the rendered notebooks), the files whose outputs are generated."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def blocks(text: str) -> list[tuple[str, str]]:
    """The ``(command, shown output)`` of every marked block in ``text``."""
    out = []
    for m in BLOCK.finditer(text):
        body = m.group("body")
        fenced = re.fullmatch(r"```[a-z]*\n(.*?)```\n", body, re.S)
        out.append((m.group("command"), fenced.group(1) if fenced else body))
    return out


def run(command: str) -> str:
    """What ``command`` prints on standard output, run from the repository root.

    ``command`` is ``caging-verify ARGS`` or ``python benchmarks/SCRIPT.py ARGS`` (a benchmark's
    report of its committed results, e.g. ``bench_targets.py --table``).
    """
    args = shlex.split(command)
    if len(args) >= 2 and args[0] == "python" and args[1].startswith("benchmarks/"):
        argv = [sys.executable, *args[1:]]
    elif args and args[0] == "caging-verify":
        argv = [sys.executable, "-m", "verify", *args[1:]]
    else:
        raise ValueError(f"a marked command must start with 'caging-verify' or 'python benchmarks/', got {command!r}")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    proc = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"{command} exited {proc.returncode}:\n{proc.stderr}")
    return proc.stdout


def normalize(output: str) -> str:
    """``output`` with its timings replaced: numbers followed by `` s`` and JSON ``"seconds"`` values."""
    return _JSON_SECONDS.sub(r"\g<1>T", _SECONDS.sub("T", output))


def fence(output: str, command: str) -> str:
    """The fenced block that shows ``output`` (JSON highlighted as such); a ``--table`` is shown as Markdown."""
    output = output if output.endswith(chr(10)) else output + chr(10)
    if "--table" in shlex.split(command):
        return output
    lang = "json" if "--json" in shlex.split(command) else ""
    return f"```{lang}\n{output}```\n"


def update(path: Path) -> int:
    """Rewrite every marked block of ``path`` with what its command prints now; the number of blocks."""
    text = path.read_text()
    n = 0

    def _sub(m: re.Match[str]) -> str:
        nonlocal n
        n += 1
        command = m.group("command")
        print(f"{path.relative_to(ROOT)}: {command}", flush=True)
        return m.group(1) + fence(run(command), command) + m.group(4)

    new = BLOCK.sub(_sub, text)
    if new != text:
        path.write_text(new)
    return n


def render_notebook(path: Path, out_dir: Path = NOTEBOOK_DIR) -> Path:
    """Execute the notebook ``path`` and write it with its outputs as ``out_dir/<stem>.md`` (figures as PNG)."""
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=600, resources={"metadata": {"path": str(path.parent)}}).execute()
    out_dir.mkdir(parents=True, exist_ok=True)
    for old in out_dir.glob(f"{path.stem}_*.png"):
        old.unlink()
    parts = [f"<!-- rendered from benchmarks/{path.name} by docs/generate.py --notebooks; do not edit -->\n"]
    figure = 0
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            parts.append(cell.source + "\n")
            continue
        if cell.cell_type != "code":
            continue
        parts.append(f"```python\n{cell.source}\n```\n")
        for o in cell.outputs:
            data = o.get("data", {})
            if o.output_type == "stream":
                parts.append(f"```\n{o.text.rstrip()}\n```\n")
            elif "image/png" in data:
                figure += 1
                name = f"{path.stem}_{figure}.png"
                (out_dir / name).write_bytes(base64.b64decode(data["image/png"]))
                parts.append(f"![figure {figure} of {path.stem}]({name})\n")
            elif "text/plain" in data:
                parts.append(f"```\n{data['text/plain'].rstrip()}\n```\n")
    out = out_dir / f"{path.stem}.md"
    out.write_text("\n".join(parts))
    return out


def main(argv: list[str]) -> int:
    """Regenerate the marked outputs (and with ``--notebooks`` the rendered notebooks)."""
    for path in markdown_files():
        update(path)
    if "--notebooks" in argv:
        for nb in sorted((ROOT / "benchmarks").glob("*.ipynb")):
            print(f"wrote {render_notebook(nb).relative_to(ROOT)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
