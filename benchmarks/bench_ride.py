"""Real-time factor of the four-FMU coupled ride and where the time goes.

Runs a ride config (default ``configs/circuit.yaml``: motorcycle, rider body, rider
controller, road sensor; 10 ms communication step) through the master for T and T/2
simulated seconds (best of three each), and reports:

- the stepping loop's real-time factor, from the difference of the two runs (so that
  neither set-up, instantiation, initialisation with the controller's arm IK and the
  rider's settling, nor result files count), in CPU seconds of this process (on a
  shared machine wall time measures the neighbours as much as the code) and in wall
  seconds;
- per FMU, the time in ``fmi2DoStep`` per simulated second and per communication step
  (``do_step_time_s`` of run.json, the T run);
- the whole run (set-up included), and the master's own loop timing when run.json has
  it (``step_loop_time_s``).

A two-step run first pays the one-time costs (imports, unpacking the FMUs).

``--grid``: every rider of the grid of issue 10 (female 1.52 m 50 kg, 1.63 m 62 kg,
1.75 m 80 kg; male 1.65 m 60 kg, 1.78 m 78 kg, 1.90 m 100 kg; strength 0.5, 1, 2; set
through the config's ``vars``), ``--repeat`` rounds over the grid (a round runs every
rider once for T, so the riders' runs interleave), one line per rider: the medians over
the rounds of the stepping loop's real-time factor (CPU seconds of this process from
the first to the last step, read by an observer, and wall, the master's own loop
timing), and of the set-up (loading the config, instantiation and initialisation: CPU
seconds, and wall, run.json's ``setup_time_s``); ``--fresh`` adds the set-up of
``cosim run`` in a new process (imports and loading the compiled kernels included).
``--rider "female 1.52 50 0.5"`` runs one rider (repeatable). A run that ends early (a
fall, a failure) is timed up to its end, and the table says where it ended.

Run: ``.venv/bin/python benchmarks/bench_ride.py [CONFIG] [--stop T] [--grid]``.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cosim
from cosim.api import load, simulate
from cosim.build import REPO_ROOT
from cosim.config import load_config
from cosim.observers import Observer

#: the rider grid of issue 10: (gender, stature m, mass kg) x strength
GRID = [(g, s, m, k) for g, s, m in (("female", 1.52, 50.0), ("female", 1.63, 62.0),
                                     ("female", 1.75, 80.0), ("male", 1.65, 60.0),
                                     ("male", 1.78, 78.0), ("male", 1.90, 100.0))
        for k in (0.5, 1.0, 2.0)]


def rider_sets(rider: tuple[str, float, float, float]) -> list[str]:
    """The ``--set`` values of a rider (the ride configs' ``vars``)."""
    g, s, m, k = rider
    return [f"gender={g}", f"stature={s:g}", f"mass={m:g}", f"strength={k:g}"]


def timed_run(config: Path, stop: float, out: Path,
              sets: list[str] | None = None) -> tuple[float, float, dict]:
    """(CPU s, wall s, run.json) of one run of ``config`` for ``stop`` s."""
    cpu0, wall0 = time.process_time(), time.perf_counter()
    result = cosim.run(config, out=out, stop=stop, progress=False, sets=sets)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    if result.metadata["status"] != "ok":
        raise SystemExit(f"{config}: run failed: {result.metadata.get('reason')}")
    return cpu, wall, result.metadata


class CpuClock(Observer):
    """CPU seconds of this process (every FMU runs in it) at the start of the stepping
    loop and after its last step."""

    def __init__(self) -> None:
        self.started_cpu = self.last_cpu = 0.0

    def started(self, time: float) -> None:
        self.started_cpu = self.last_cpu = _cpu()

    def stepped(self, steps: int, time: float) -> None:
        self.last_cpu = _cpu()


def _cpu() -> float:
    return time.process_time()


def clocked_run(config: Path, stop: float, out: Path, sets: list[str]) -> dict[str, float]:
    """One run: the stepping loop's CPU and wall seconds, the set-up's CPU and wall
    seconds (load and check the config, instantiate, initialise)."""
    clock = CpuClock()
    cpu0 = _cpu()
    result = simulate(load(config, sets, stop), out, observers=[clock])
    meta = result.metadata  # a fall or a failure ends the run: timed up to there
    return {"loop_cpu": clock.last_cpu - clock.started_cpu,
            "loop_wall": meta["step_loop_time_s"], "setup_wall": meta["setup_time_s"],
            "setup_cpu": clock.started_cpu - cpu0, "simulated": meta["simulated_time_s"]}


def fresh_setup(config: Path, sets: list[str], out: Path) -> float:
    """Set-up wall seconds (run.json's ``setup_time_s``) of ``cosim run`` in a new
    process for two communication steps: what a user waits for before the first step
    (imports, loading the compiled kernels, instantiation and initialisation)."""
    cmd = [sys.executable, "-m", "cosim.cli", "run", str(config), "--stop", "0.02",
           "--out", str(out)] + [a for kv in sets for a in ("--set", kv)]
    subprocess.run(cmd, check=False, capture_output=True)
    return json.loads((out / "run.json").read_text())["setup_time_s"]


def grid(config: Path, riders: list[tuple], stop: float, rounds: int, fresh: bool) -> None:
    """The ``--grid`` table (module doc)."""
    rows: dict[tuple, list[dict[str, float]]] = {r: [] for r in riders}
    with tempfile.TemporaryDirectory() as tmp:
        timed_run(config, 0.02, Path(tmp) / "warm", rider_sets(riders[0]))
        for _ in range(rounds):
            for r in riders:
                sets = rider_sets(r)
                row = clocked_run(config, stop, Path(tmp) / "run", sets)
                if fresh:
                    row["fresh_setup"] = fresh_setup(config, sets, Path(tmp) / "fresh")
                rows[r].append(row)
    print(f"{config.name}: riders of the grid, {stop:g} s runs, medians of {rounds} "
          f"interleaved rounds; load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    print(f"  {'rider':<26} {'loop CPU':>9} {'loop wall':>10} {'set-up CPU':>11} "
          f"{'set-up wall':>12}" + (f" {'new process':>12}" if fresh else ""))
    med: dict[tuple, dict[str, float]] = {}
    for r, vals in rows.items():
        for v in vals:  # real-time factors of the time simulated (to a fall, if one)
            v["rtf_cpu"] = v["simulated"] / v["loop_cpu"]
            v["rtf_wall"] = v["simulated"] / v["loop_wall"]
        med[r] = m = {k: statistics.median(v[k] for v in vals) for k in vals[0]}
        name = f"{r[0]} {r[1]:.2f} m {r[2]:.0f} kg x{r[3]:g}"
        fell = "" if m["simulated"] >= stop - 1e-9 else f"  (ended at {m['simulated']:.2f} s)"
        print(f"  {name:<26} {m['rtf_cpu']:8.1f}x {m['rtf_wall']:9.1f}x "
              f"{m['setup_cpu']:9.2f} s {m['setup_wall']:10.2f} s"
              + (f" {m['fresh_setup']:10.2f} s" if fresh else "") + fell)
    worst = min(m["rtf_cpu"] for m in med.values())
    key = "fresh_setup" if fresh else "setup_wall"
    longest = max(m[key] for m in med.values())
    print(f"  slowest rider: {worst:.1f}x real time (loop CPU; goal >= 20x); longest set-up "
          f"{longest:.2f} s wall ({'new process' if fresh else 'in process'}; goal <= 1.5 s)")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", nargs="?", default=str(REPO_ROOT / "configs" / "circuit.yaml"))
    ap.add_argument("--stop", type=float, default=20.0, help="simulated time T (s)")
    ap.add_argument("--repeat", type=int, default=3,
                    help="best of this many runs each (--grid: rounds, medians)")
    ap.add_argument("--grid", action="store_true", help="every rider of the grid")
    ap.add_argument("--fresh", action="store_true",
                    help="--grid: also each rider's set-up in a new cosim run process")
    ap.add_argument("--rider", action="append", default=[],
                    help='one rider, "GENDER STATURE MASS STRENGTH" (repeatable)')
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.ERROR)
    config = Path(args.config)
    if args.grid or args.rider:
        riders = [(g, float(s), float(m), float(k)) for g, s, m, k in
                  (r.split() for r in args.rider)] or GRID
        grid(config, riders, args.stop, args.repeat, args.fresh)
        return
    cfg = load_config(config)
    step = cfg.master.step
    multiples = {name: spec.step_multiple for name, spec in cfg.fmus.items()}
    with tempfile.TemporaryDirectory() as tmp:
        timed_run(config, 2 * step, Path(tmp) / "warm")  # imports, FMU extraction
        half = [timed_run(config, args.stop / 2, Path(tmp) / "half") for _ in range(args.repeat)]
        full = [timed_run(config, args.stop, Path(tmp) / "full") for _ in range(args.repeat)]
    cpu_h, wall_h = min(r[0] for r in half), min(r[1] for r in half)
    cpu_f, wall_f = min(r[0] for r in full), min(r[1] for r in full)
    meta = min(full, key=lambda r: r[1])[2]
    loop_cpu, loop_wall = cpu_f - cpu_h, wall_f - wall_h
    sim = args.stop / 2
    print(f"{config.name}: {args.stop:g} s simulated, communication step {1e3 * step:g} ms")
    print(f"  stepping loop: {sim / loop_cpu:.1f}x real time (CPU), "
          f"{sim / loop_wall:.1f}x (wall); {1e3 * loop_cpu / sim:.0f} ms CPU per simulated s")
    if "step_loop_time_s" in meta:  # the master's own timing of its loop (T run)
        print(f"  stepping loop as the master times it: {meta['step_loop_time_s']:.2f} s "
              f"({args.stop / meta['step_loop_time_s']:.1f}x real time)")
    print(f"  whole run incl. set-up: {wall_f:.1f} s wall "
          f"({args.stop / wall_f:.1f}x real time; run.json: {meta['real_time_factor']:.1f}x)")
    print(f"  {'FMU':<11} {'step':>7} {'doStep s':>9} {'ms per sim s':>13} {'ms per step':>12}")
    total = 0.0
    for name, t in meta["do_step_time_s"].items():
        m = multiples.get(name, 1)
        steps = round(args.stop / (m * step))
        total += t
        print(f"  {name:<11} {1e3 * m * step:5.0f} ms {t:9.2f} {1e3 * t / args.stop:13.1f} "
              f"{1e3 * t / steps:12.3f}")
    print(f"  {'all doStep':<11} {'':>7} {total:9.2f} {1e3 * total / args.stop:13.1f}")
    loop = meta.get("step_loop_time_s", 2.0 * loop_cpu)
    print(f"  master and FMI get/set (loop minus doStep): "
          f"{1e3 * (loop - total) / args.stop:.1f} ms per simulated s")

if __name__ == "__main__":
    main()
