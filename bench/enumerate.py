"""Enumeration speed: Redelmeier's generator against the naive grow-and-dedupe reference.

Run: ``python bench/enumerate.py [--max-n 12] [--reference-n 8]``. Prints, per n,
the configurations per second of the generator (every configuration is consumed
as the canonical packed int the explorer takes), and for the reference size the
ratio of the two measured in this same run. No assertion on time: this is a
measurement, not a test.
"""

import argparse
import os
import platform
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

from reference import naive_animals  # noqa: E402

from verifier.world.enumerate import fixed_configurations  # noqa: E402


def timed(fn):
    start = time.perf_counter()
    result = fn()
    return result, time.perf_counter() - start


def consume(n):
    """Count configurations and fold them into a checksum so none is skipped."""
    count = checksum = 0
    for mask in fixed_configurations(n):
        count += 1
        checksum ^= hash(mask)
    return count


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-n", type=int, default=12)
    parser.add_argument("--reference-n", type=int, default=8)
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    print(f"{'n':>3} {'configurations':>15} {'seconds':>9} {'per second':>12}")
    for n in range(6, args.max_n + 1):
        count, seconds = timed(lambda: consume(n))
        print(f"{n:>3} {count:>15} {seconds:>9.2f} {count / seconds:>12,.0f}")
    n = args.reference_n
    ref, ref_seconds = timed(lambda: naive_animals(n))
    fast, fast_seconds = timed(lambda: set(fixed_configurations(n)))
    assert ref == fast, "generator and reference disagree"
    print(f"n={n}: reference {ref_seconds:.3f} s, generator {fast_seconds:.3f} s, "
          f"speed-up x{ref_seconds / fast_seconds:.1f} (same {len(ref)} configurations)")


if __name__ == "__main__":
    main()
