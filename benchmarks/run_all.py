"""`make bench`: run every benchmark script under benchmarks/ and collect their figures.

Each script prints lines `name: value unit`; this runner prints them all again at the end
so one log holds every figure, and fails if a script fails.
"""

from __future__ import annotations

import re
import subprocess
import sys
import time
from pathlib import Path

# The full protocol with 2 workers runs for real (about 5 minutes); with 1 worker it is
# estimated from a tenth of it (bench_twin.py), to keep `make bench` under 15 minutes.
ARGUMENTS = {"bench_twin.py": ["--full", "--workers", "2"], "bench_serve.py": ["--seconds", "10", "--client", "raw", "httpx"]}
FIGURE = re.compile(r"^[A-Za-z0-9_.\-]+: -?[0-9.]+(e[-+]?\d+)? ?\S*.*$")


def main() -> int:
    here = Path(__file__).resolve().parent
    scripts = sorted(p for p in here.glob("bench_*.py"))
    figures: list[str] = []
    failed = []
    for script in scripts:
        print(f"== {script.name}", flush=True)
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, str(script), *ARGUMENTS.get(script.name, [])], capture_output=True, text=True)
        sys.stdout.write(proc.stdout)
        if proc.returncode != 0:
            sys.stdout.write(proc.stderr[-4000:])
            failed.append(script.name)
        figures += [line for line in proc.stdout.splitlines() if FIGURE.match(line)]
        print(f"   ({time.perf_counter() - start:.1f} s)", flush=True)
    print("\n== all figures")
    print("\n".join(figures))
    if failed:
        print(f"failed: {', '.join(failed)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
