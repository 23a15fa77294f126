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
