"""Running Debian's LAMMPS from the tests (tests/test_lammps.py, test_lammps_shake.py): the
programs, the skip-or-fail rule, and the mpirun line."""
import os
import shutil

import pytest

LMP = shutil.which("lmp")
MPIRUN = shutil.which("mpirun")


def need_lammps():
    """Skip without lmp and mpirun, except in CI (CI or IMSBC_REQUIRE_LAMMPS=1): fail."""
    if LMP and MPIRUN:
        return
    if os.environ.get("CI") or os.environ.get("IMSBC_REQUIRE_LAMMPS") == "1":
        pytest.fail("CI / IMSBC_REQUIRE_LAMMPS=1 but no lmp and mpirun on PATH "
                    "(.ci/run installs Debian's lammps and openmpi-bin)")
    pytest.skip("LAMMPS not installed (.ci/run installs it)")


def mpirun(ranks):
    """mpirun with Open MPI's defaults (ranks bound to cores, polling): on this shared
    2-core machine the small tilt took 14 s so, 70 s unbound and 367 s with
    mpi_yield_when_idle (every message then waits for the scheduler)."""
    root = ["--allow-run-as-root"] if hasattr(os, "geteuid") and os.geteuid() == 0 else []
    over = ["--oversubscribe"] if (os.cpu_count() or 1) < ranks else []
    return [MPIRUN, "-np", str(ranks), *root, *over]
