"""The libcosim baseline of `flexarm bench`: an .ssp as it is, run by libcosim (the OSP library,
through libcosimpy) at a fixed step, as tests/python/test_libcosim.py runs it.

    python bench_libcosim.py SSP STOP STEP     prints: load_seconds simulate_until_seconds

`flexarm bench` times this whole process too (Python start, imports, unpacking included).
"""

import sys
import time

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level


def main():
    ssp, stop, step = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    log_output_level(CosimLogLevel.ERROR)
    start = time.perf_counter()
    ex = CosimExecution.from_ssp_file(ssp, step_size=round(step * 1e9))
    loaded = time.perf_counter()
    if not ex.simulate_until(round(stop * 1e9)):
        sys.exit("libcosim: simulate_until failed")
    done = time.perf_counter()
    print(loaded - start, done - loaded)


if __name__ == "__main__":
    main()
