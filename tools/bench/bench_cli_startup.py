"""Start-up time of the CLI: ``gaitstack --help`` and ``gaitstack validate quickstart.toml`` against a
bare ``python -c "import gaitstack"`` in the same run (interleaved, median of N), so the ratio reads
through the machine's noise.

    uv run python tools/bench/bench_cli_startup.py [--repeats 9]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = Path(sys.executable).with_name("gaitstack")
COMMANDS = {
    "python -c 'import gaitstack'": [sys.executable, "-c", "import gaitstack"],
    "gaitstack --help": [str(SCRIPT), "--help"],
    "gaitstack validate quickstart.toml": [str(SCRIPT), "validate", "integration/manifests/quickstart.toml"],
}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=9)
    args = parser.parse_args()
    times: dict[str, list[float]] = {k: [] for k in COMMANDS}
    for _ in range(args.repeats):
        for name, cmd in COMMANDS.items():
            start = time.perf_counter()
            subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
            times[name].append(time.perf_counter() - start)
    base = statistics.median(times["python -c 'import gaitstack'"])
    for name, values in times.items():
        med = statistics.median(values)
        print(f"{name:40s} median {med:.3f} s (min {min(values):.3f}, max {max(values):.3f}), {med / base:.2f}x import")


if __name__ == "__main__":
    main()
