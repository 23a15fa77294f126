"""Start-up: ``screwsym analyze`` on a small JSON against ``python -c "import numpy"``.

Both commands run as fresh processes, interleaved (one of each per round), and the medians are
compared. Two settings:

* with bytecode caches (``__pycache__`` written and read, as for an installed package): the
  figure a user sees;
* with ``PYTHONDONTWRITEBYTECODE=1`` and an empty ``PYTHONPYCACHEPREFIX``: every module of
  both commands (NumPy's too) compiled from source on every start, the worst case.

Run: ``python -m benchmarks.startup [--rounds 15]`` (part of ``make bench``). The issue-14
target is ≤ 2× with caches.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SMALL = {"name": "two joints", "layout": "omega_v", "jacobian": [[0, 0], [0, 0], [1, 1], [0, 1], [0, 0], [0, 0]]}


def _screwsym() -> list[str]:
    exe = Path(sys.executable).with_name("screwsym")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "screwsym.cli"]


def _run(cmd: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t0


def measure(rounds: int, *, cached: bool) -> tuple[float, float]:
    """Median seconds of (screwsym analyze small.json, python -c 'import numpy')."""
    with tempfile.TemporaryDirectory() as tmp:
        small = Path(tmp) / "small.json"
        small.write_text(json.dumps(SMALL))
        env = dict(os.environ)
        if cached:
            env.pop("PYTHONDONTWRITEBYTECODE", None)
            env.pop("PYTHONPYCACHEPREFIX", None)
        else:
            env["PYTHONDONTWRITEBYTECODE"] = "1"
            env["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "nocache")  # no cache is read
        a_cmd = [*_screwsym(), "analyze", str(small)]
        b_cmd = [sys.executable, "-c", "import numpy"]
        for cmd in (a_cmd, b_cmd):  # warm-up: write the caches, fill the OS file cache
            _run(cmd, env)
        a, b = [], []
        for _ in range(rounds):
            a.append(_run(a_cmd, env))
            b.append(_run(b_cmd, env))
    return statistics.median(a), statistics.median(b)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=15)
    args = ap.parse_args(argv)
    print(f"start-up, median of {args.rounds} interleaved runs (load {os.getloadavg()[0]:.2f})")
    print(f"{'setting':<34} {'screwsym analyze':>17} {'import numpy':>13} {'ratio':>7}  target")
    for cached, label in ((True, "bytecode caches (installed)"), (False, "no bytecode caches (from source)")):
        a, b = measure(args.rounds, cached=cached)
        target = "≤ 2" if cached else ""
        print(f"{label:<34} {a * 1e3:>14.0f} ms {b * 1e3:>10.0f} ms {a / b:>6.2f}×  {target}")


if __name__ == "__main__":
    main()
