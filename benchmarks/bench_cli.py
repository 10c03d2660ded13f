"""Start-up times of the command line (lazy imports); prints JSON. Run by hand: ``make bench``.

* ``pendulab --help`` (target 0.2 s): imports no numerics at all;
* ``pendulab linearize furuta --json`` (target 0.6 s warm, issue 10): numpy only, python-control
  deferred until a python-control object is asked for;
* ``python -c "import control"`` measured in the same run, for comparison.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time


def _time(cmd: list[str], n: int) -> dict[str, float]:
    subprocess.run(cmd, capture_output=True, check=True)  # warm the OS file cache
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        ts.append(time.perf_counter() - t0)
    return {"min": min(ts), "median": statistics.median(ts)}


def main() -> int:
    print(json.dumps({
        "pendulab_help_s": _time([sys.executable, "-m", "pendulab", "--help"], 15),
        "pendulab_help_target_s": 0.2,
        "linearize_json_s": _time([sys.executable, "-m", "pendulab", "linearize", "furuta", "--json"], 9),
        "linearize_json_target_s": 0.6,
        "import_control_s": _time([sys.executable, "-c", "import control"], 5),
    }, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
