"""What a Python `simulate()` adds over the Rust call: the median of
(wall time of `problem.simulate()`) − (`result.elapsed_s`, the Rust
simulation alone, timed inside the extension) over repeated calls, and the
least of them (the median includes the wait for a core on a loaded machine:
the call hands the simulation to a worker thread and waits for it).

    python examples/python/overhead.py [--calls 50] [--full]
"""

import argparse
import statistics
import time

import flapopt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=50)
    ap.add_argument("--full", action="store_true", help="the benchmark's own numerics")
    args = ap.parse_args()
    p = flapopt.Problem.benchmark()
    if not args.full:
        p.set("numerics.strips", 10)
        p.set("numerics.steps_per_cycle", 100)
    p.simulate()  # warm up
    walls, extra = [], []
    for _ in range(args.calls):
        t0 = time.perf_counter()
        r = p.simulate()
        wall = time.perf_counter() - t0
        walls.append(wall)
        extra.append(wall - r.elapsed_s)
    w, e = statistics.median(walls), statistics.median(extra)
    print(f"{args.calls} calls: simulate() median {w * 1e3:.2f} ms, of which the binding "
          f"adds {e * 1e6:.0f} µs median, {min(extra) * 1e6:.0f} µs least "
          f"({100 * e / w:.2f} % / {100 * min(extra) / w:.2f} %); to_dict() + timeseries: ", end="")
    t0 = time.perf_counter()
    for _ in range(args.calls):
        r.to_dict()
        r.timeseries
    print(f"{(time.perf_counter() - t0) / args.calls * 1e6:.0f} µs per result")


if __name__ == "__main__":
    main()
