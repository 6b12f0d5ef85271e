"""Peak resident memory of a default `python -m mogx.collect` (the demo preset), in a fresh process.

    python benchmarks/peak_memory.py [--attempts N]   # N: cut the demo short (the batch sets the peak)

Writes benchmarks/results/peak_memory.json.
"""

import argparse
import resource
import subprocess
import sys
import tempfile
import time

from _common import save


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--attempts", type=int, help="attempts instead of the demo's 256")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "mogx.collect", "--quiet", "--out", out]
        if args.attempts:
            cmd += ["--attempts", str(args.attempts)]
        start = time.perf_counter()
        subprocess.run(cmd, check=True)
        seconds = time.perf_counter() - start
    peak_gib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 2**20  # ru_maxrss is KiB on Linux
    result = {"command": " ".join(cmd[1:3] + cmd[5:]) or "python -m mogx.collect", "peak_rss_gib": peak_gib,
              "wall_s": seconds}
    print(f"peak RSS {peak_gib:.2f} GiB ({seconds:.0f} s)")
    save("peak_memory", result, show=False)


if __name__ == "__main__":
    main()
