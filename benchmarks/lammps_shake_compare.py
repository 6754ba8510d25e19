"""The tool and LAMMPS shaking the same exported tank: responses and runtimes.

    PYTHONPATH=. python benchmarks/lammps_shake_compare.py [--material materials/glass_beads.yaml]
        [--fidelity quick] [--cases heave:0.5,heave:2,sway:0.2,sway:2] [--amplitude-m 0.01]
        [--fill-fraction 0.3] [--measure-cycles 2] [--seed 0] [--ranks 1]
        [--out /tmp/lammps_shake_compare]

For each case AXIS:GAMMA, at the frequency where the amplitude reaches that peak
acceleration (rounded to 1 mHz): exports the shaking run (``export-lammps --test AXIS``:
the tool's own filled tank), runs LAMMPS on it (``mpirun -np R lmp -in in.AXIS``), reads
it back through the tool's response measure (``import-lammps``) and runs the tool's own
``shake`` of the same packing (the same seed, fill fraction and stiffness). Prints one line
per case and a JSON summary: both engines' horizontal and vertical responses [d], the
tool's threshold for the axis, and the runtimes (LAMMPS's wall time of the run; the
tool's wall time of shake, its fill included). A comparison, never a dependency.

Measured (19 Dec 2026, glass beads, quick, A = 0.01 m, fill 0.3 (about 440 grains), 2
measured cycles, seed 0, LAMMPS 29 Sep 2021 on 1 rank, niced on the shared 2-core
machine), responses along the axis LAMMPS / tool [d]: heave Gamma 0.5 (3.524 Hz) 0.0083 /
0.0083, Gamma 2 (7.048 Hz) 2.433 / 2.426 (threshold 0.1 d); sway Gamma 0.2 (2.229 Hz)
0.057 / 0.057, Gamma 2 (7.048 Hz) 2.81 / 3.08 (threshold 1 d); LAMMPS 3 to 5 s a run, the
tool 1.3 to 1.6 s. With --amplitude-m 0.1 (the seed's; about 435 grains): heave Gamma 0.5
0.0037 / 0.0020, Gamma 2 7.34 / 7.36; sway Gamma 0.2 0.064 / 0.058, Gamma 2 21.2 / 21.3;
LAMMPS 25 to 43 s, the tool 9 to 14 s.
"""
import argparse
import json
import os
import shutil
import subprocess
import time
from pathlib import Path

from imsbc_tool.experiments.shaking import DEFAULT_THRESHOLD_D, frequency_for_gamma, shake
from imsbc_tool.export.lammps_shake import export_shake, import_shake
from imsbc_tool.fidelity import get_preset
from imsbc_tool.material import load_material


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--material", default="materials/glass_beads.yaml")
    ap.add_argument("--fidelity", default="quick")
    ap.add_argument("--cases", default="heave:0.5,heave:2,sway:0.2,sway:2")
    ap.add_argument("--amplitude-m", type=float, default=0.01)
    ap.add_argument("--fill-fraction", type=float, default=0.3)
    ap.add_argument("--measure-cycles", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--out", default="/tmp/lammps_shake_compare")
    args = ap.parse_args(argv)
    material = load_material(args.material)
    fid = get_preset(args.fidelity)
    lmp = shutil.which("lmp")
    mpirun = ["mpirun", "-np", str(args.ranks)] + (
        ["--allow-run-as-root"] if os.geteuid() == 0 else [])
    rows = []
    for case in args.cases.split(","):
        axis, gamma = case.split(":")
        f = round(frequency_for_gamma(args.amplitude_m, float(gamma)), 3)
        folder = Path(args.out) / f"{axis}_{gamma}"
        shutil.rmtree(folder, ignore_errors=True)
        m = export_shake(material, fid, axis, f, folder, amplitude_m=args.amplitude_m,
                         fill_fraction=args.fill_fraction, seed=args.seed,
                         measure_cycles=args.measure_cycles)
        t0 = time.perf_counter()
        subprocess.run(mpirun + [lmp, "-in", f"in.{axis}", "-var", "seed", str(args.seed),
                                 "-log", f"log_{args.seed}.lammps", "-screen", "none"],
                       cwd=folder, check=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
        lammps_s = time.perf_counter() - t0
        sec = import_shake(folder)[0][axis]
        t0 = time.perf_counter()
        tool = shake(material, fid, axis, f, amplitude_m=args.amplitude_m,
                     fill_fraction=args.fill_fraction, seed=args.seed,
                     measure_cycles=args.measure_cycles)
        tool_s = time.perf_counter() - t0
        row = {"axis": axis, "gamma": float(gamma), "frequency_hz": f,
               "particles": m["particles"][str(args.seed)], "steps": m["steps"],
               "threshold_d": DEFAULT_THRESHOLD_D[axis],
               "lammps": {"response_d": sec["response_d"],
                          "response_vertical_d": sec["response_vertical_d"],
                          "runtime_s": lammps_s},
               "tool": {"response_d": tool.response_d,
                        "response_vertical_d": tool.response_vertical_d,
                        "runtime_s": tool_s}}
        rows.append(row)
        key = "response_vertical_d" if axis == "heave" else "response_d"
        print(f"{axis} Gamma {gamma} ({f} Hz, {row['particles']} grains): LAMMPS "
              f"{row['lammps'][key]:.4g} d ({lammps_s:.1f} s), tool {row['tool'][key]:.4g} d "
              f"({tool_s:.1f} s), threshold {row['threshold_d']:g} d", flush=True)
    summary = {"material": material.name, "fidelity": fid.name,
               "amplitude_m": args.amplitude_m, "fill_fraction": args.fill_fraction,
               "measure_cycles": args.measure_cycles, "ranks": args.ranks, "cases": rows}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
