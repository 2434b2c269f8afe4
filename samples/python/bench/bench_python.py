"""Benchmarks of the Python module (figures in docs/python.md).

1. Per-configuration cost of Plan.evaluate from Python on a 10^5-configuration sweep of
   the paper's four-bar against the same batched evaluation called from C++
   (bench_python_cpp, the same code), interleaved repetitions, medians of the CPU time of
   the calling thread (the machine is shared), each side warmed up by one call first.
2. The design study's throughput (designs per second) with 1 and 2 Dask workers
   (LocalCluster, one thread each) and serially in this process.

Usage: PYTHONPATH=build/release/samples/python python3 samples/python/bench/bench_python.py \\
           --cpp build/release/samples/python/bench_python_cpp [--repetitions 7] [--designs 2000]
"""

import argparse
import os
import pathlib
import statistics
import subprocess
import time

import numpy as np

import dyad

SAMPLES = pathlib.Path(__file__).resolve().parents[2]


def evaluate_overhead(cpp, n, repetitions):
    model = SAMPLES / "fourbar.yaml"
    m = dyad.load(model)
    plan = m.decompose()
    d = m.motion["drivers"][0]
    x = np.linspace(d["start"], d["stop"], n)
    xd = np.full(n, 10.0)
    python, table, loop, reused = [], [], [], []
    plan.evaluate(x, xd)  # warm-up: the allocator's first touch of the columns' pages
    for _ in range(repetitions):
        start = time.thread_time()
        result = plan.evaluate(x, xd)
        python.append((time.thread_time() - start) / n * 1e9)
        assert len(result) == n
        del result
        lines = subprocess.run([cpp, str(model), str(n), "2"], capture_output=True, text=True, check=True).stdout
        warm = lines.splitlines()[-1].split()  # the second repetition: warmed up as the Python side
        table.append(float(warm[1]))
        loop.append(float(warm[3]))
        reused.append(float(warm[5]))
    p, t, l, r = (statistics.median(v) for v in (python, table, loop, reused))
    print(f"evaluate, four-bar, {n} configurations, {repetitions} interleaved repetitions (medians):")
    print(f"  Python Plan.evaluate        {p:8.1f} ns per configuration")
    print(f"  C++ evaluateTable (same)    {t:8.1f} ns per configuration (fresh memory, as each Python call)")
    print(f"  C++ evaluateTable, reused   {r:8.1f} ns per configuration (memory the previous call freed)")
    print(f"  C++ library loop (states)   {l:8.1f} ns per configuration")
    print(f"  Python overhead             {100 * (p - t) / t:+8.1f} % of the C++ time")


def crank_rocker(model, design):
    a, b, c = design["a"], design["b"], design["c"]
    d = 1.0 - a
    if not abs(b - c) < d < b + c:
        raise ValueError("no assembly with the crank at 0°")
    along = (d * d + b * b - c * c) / (2 * d)
    return model.with_points({"P": (a, 0.0), "Q": (a + along, np.sqrt(b * b - along * along))})


MODEL = """
points: {O: [0, 0], P: [0.3, 0], Q: [0.6, 0.8], R: [1, 0]}
links:
  ground:  {points: [O, R]}
  crank:   {points: [O, P], mass: 0.5}
  coupler: {points: [P, Q], mass: 1.0}
  rocker:  {points: [R, Q], mass: 0.8}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
actuators:
  motor: {type: angle, joint: O}
motion: {by: motor, from: 0 deg, to: 360 deg, steps: 73, speed: 10 rad/s}
loads:
  - {type: torque, link: rocker, value: -5}
"""


def study_throughput(count, repetitions):
    import distributed

    model = dyad.loads(MODEL, "crank-rocker")
    rng = np.random.default_rng(1)
    designs = [
        {"a": float(a), "b": float(b), "c": float(c)}
        for a, b, c in zip(rng.uniform(0.15, 0.45, count), rng.uniform(0.7, 1.3, count), rng.uniform(0.5, 1.1, count))
    ]
    print(f"design study, crank-rocker, 73 steps per design, {count} designs (median of {repetitions}):")
    print("  (wall: designs per second of wall time; cpu: per CPU-second of the processes that evaluate)")
    wall, cpu = [], []
    for _ in range(repetitions):
        start, used = time.perf_counter(), time.process_time()
        dyad.study(model, designs, crank_rocker, scheduler="serial")
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - used)
    print(f"  serial, in this process     wall {count / statistics.median(wall):7.0f}   cpu {count / statistics.median(cpu):7.0f}")
    for workers in (1, 2):
        with distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster, distributed.Client(cluster) as client:
            dyad.study(model, designs[:50], crank_rocker, client=client)  # warm the workers up
            wall, cpu = [], []
            for _ in range(repetitions):
                before = client.run(time.process_time)
                start = time.perf_counter()
                dyad.study(model, designs, crank_rocker, client=client)
                wall.append(time.perf_counter() - start)
                after = client.run(time.process_time)
                cpu.append(sum(after[w] - before[w] for w in before))
        print(
            f"  Dask, {workers} worker(s)            wall {count / statistics.median(wall):7.0f}   "
            f"cpu {count / statistics.median(cpu):7.0f}"
        )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cpp", required=True, help="the bench_python_cpp executable")
    parser.add_argument("--configurations", type=int, default=100_000)
    parser.add_argument("--repetitions", type=int, default=7)
    parser.add_argument("--designs", type=int, default=2000)
    args = parser.parse_args()
    evaluate_overhead(args.cpp, args.configurations, args.repetitions)
    study_throughput(args.designs, 3)
    print("load average (1, 5, 15 min):", " ".join(f"{v:.1f}" for v in os.getloadavg()))
