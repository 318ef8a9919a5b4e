"""The fmpy baseline of `flexarm bench`: the De Luca Eq. 41 loop with inversion feedback
scripted in FMPy (the Jacobi twin of tests/python/test_master.py).

    python bench_fmpy.py STOP REPEATS      prints: median min max wall seconds
"""

import sys
import time

from test_master import twin


def main():
    stop, repeats = float(sys.argv[1]), int(sys.argv[2])
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        twin("jacobi", "InversionFeedback", {}, stop, every=int(round(stop / 1e-3)))
        times.append(time.perf_counter() - start)
    times.sort()
    print(times[len(times) // 2], times[0], times[-1])


if __name__ == "__main__":
    main()
