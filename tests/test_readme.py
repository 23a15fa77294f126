"""The README's library tour runs as written."""

from pathlib import Path


def test_readme_library_tour_runs():
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    block = text.split("## The library")[1].split("```python")[1].split("```")[0]
    namespace: dict = {}
    exec(compile(block, "README.md", "exec"), namespace)  # our own README, not untrusted input
    res = namespace["res"]
    assert res.partition.screw == 2 and res.partition.translation == 1


def test_readme_kernel_example_runs():
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    block = text.split("## Derivations and generated kernels")[1].split("```python")[1].split("```")[0]
    namespace: dict = {}
    exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["w"].pitches.shape == (1000, 3)
    assert abs(namespace["rps"].pitches[0] + 0.117159) < 1e-5


def test_layout_names_only_files_that_exist():
    """Every path the Layout block (docs/development.md) names exists (a folder ends with /; the names after a
    folder on its lines are inside it), and every library module is named."""
    import re

    root = Path(__file__).resolve().parents[1]
    text = (root / "docs" / "development.md").read_text(encoding="utf-8")
    block = text.split("## Layout")[1].split("```")[1]
    top = sub = None
    named = set()
    for line in block.splitlines():
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip())
        head = re.split(r"\s{2,}", line.strip())[0]
        if indent == 0:
            top, sub = head.split()[0].rstrip("/"), None
            for name in head.split():
                named.add(name.rstrip("/"))
            continue
        if indent == 2:
            sub = None
            names = head.split()
        else:  # a continuation line: the description of the last folder lists its files
            names = []
        desc = line.strip() if indent > 2 else (line.strip()[len(head) :] if head.endswith("/") else "")
        for name in names:
            named.add(f"{top}/{name.rstrip('/')}")
            if name.endswith("/"):
                sub = f"{top}/{name.rstrip('/')}"
        if sub is not None:
            for f in re.findall(r"\b([\w]+\.(?:py|md|json))\b", desc):
                named.add(f"{sub}/{f}")
    missing = sorted(p for p in named if not (root / p).exists())
    assert not missing, f"the Layout names missing files: {missing}"
    modules = {f"screwsym/{p.name}" for p in (root / "screwsym").glob("*.py") if p.name != "__init__.py"}
    assert not sorted(modules - named), f"library modules the Layout does not name: {sorted(modules - named)}"
