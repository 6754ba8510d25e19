"""The Dask executor (issue 15): the same tasks on a LocalCluster of two worker processes
give the same numbers as the process pool, the search's batches go through its map, and a
worker killed in the middle of a filling is replaced and the filling ends as it would have.
Dask is in the test extra (pip install ".[test]")."""
import dataclasses
import os
import signal
import time

import pytest

from imsbc_tool import api
from imsbc_tool.experiments.frequency_search import critical_frequency
from imsbc_tool.experiments.tilting_box import run_filling
from imsbc_tool.fidelity import get_preset
from imsbc_tool.material import load_material

GLASS = "materials/glass_beads.yaml"
TIMING_KEYS = {"runtime_s", "provenance"}


def _untimed(value):
    if isinstance(value, dict):
        return {k: _untimed(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [_untimed(v) for v in value]
    return value


def _step_response(f):
    return 0.0 if f < 1.234 else 1.0


@pytest.mark.physics
def test_dask_gives_the_process_pools_numbers(cluster):
    """Two quick fillings of glass beads (5 deg/s) on the cluster and on a process pool:
    every number of the results is the same (timings and provenance apart)."""
    kw = dict(tests=["tilt"], fidelity="quick", fillings=2, rate_deg_per_s=5.0, seed=3)
    on_dask = api.assess(GLASS, executor=cluster.get_executor(pure=False), jobs=2, **kw)
    on_pool = api.assess(GLASS, jobs=2, **kw)
    a, b = _untimed(on_dask.results), _untimed(on_pool.results)
    assert a["tilt"]["fillings"] == b["tilt"]["fillings"]
    assert a == b
    assert on_dask.angle_of_repose_deg == on_pool.angle_of_repose_deg is not None


def test_a_search_batches_through_the_clusters_map(cluster):
    """The critical-frequency search evaluates its batches with the executor's map: on the
    cluster it evaluates the same frequencies and finds the same bracket as in-process."""
    ex = cluster.get_executor(pure=False)
    serial = critical_frequency(_step_response, 0.2, 3.0, 0.5, tolerance_hz=0.01)
    parallel = critical_frequency(_step_response, 0.2, 3.0, 0.5, tolerance_hz=0.01,
                                  executor=ex)
    assert parallel.sweep == serial.sweep and parallel.bracket_hz == serial.bracket_hz
    assert serial.bracket_hz[0] < 1.234 <= serial.bracket_hz[1]


@pytest.mark.physics
def test_a_killed_worker_is_replaced_and_the_filling_ends_as_it_would_have(cluster):
    """SIGKILL to the worker running a filling: Dask runs it again on a worker (pure=False:
    not merged, retried), and the onset is the one the same filling gives in-process."""
    # the 48 x 16 mm box (92 beads) at 1 deg/s: seed 11 slides at 49 deg and the filling
    # runs for about 5 s on a warm, idle worker (10 s on a loaded machine), so the kill,
    # a second after the worker takes it, lands while it runs (the quick box took 15 s;
    # at 5 deg/s a filling ended in 2.5 s, before a fixed wait was over)
    glass = load_material(GLASS)
    quick = dataclasses.replace(get_preset("quick"), name="small", box_scale=0.08)
    ex = cluster.get_executor(pure=False)
    rate = 1.0
    fut = ex.submit(run_filling, glass, quick, rate, 11)
    busy, t0 = [], time.monotonic()
    while not busy and time.monotonic() - t0 < 120.0:
        time.sleep(0.2)
        busy = [addr for addr, tasks in cluster.processing().items() if tasks]
    assert busy, "the filling was not running on any worker"
    time.sleep(1.0)                            # into the filling, not while it is unpacked
    assert not fut.done(), "the filling ended before the worker was killed"
    pids = cluster.run(os.getpid)
    os.kill(pids[busy[0]], signal.SIGKILL)
    filling = fut.result(timeout=600)
    expected = run_filling(glass, quick, rate, 11)
    assert filling.onset_angle_deg == expected.onset_angle_deg
    assert filling.trace["com_x_m"].tobytes() == expected.trace["com_x_m"].tobytes()
