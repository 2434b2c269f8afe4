"""The GIL is released while the engine evaluates: Python threads run sweeps and batched
evaluations (of plans and compiled programs) at the same time, and each gets what it gets
alone."""

import threading
import time

import numpy as np
import pytest

import dyad


def columns(table):
    return {n: np.array(table[n]) for n in table.names if table[n].dtype.kind == "f"}


def same(a, b):
    return a.keys() == b.keys() and all(np.array_equal(a[n], b[n], equal_nan=True) for n in a)


def test_two_threads_evaluate_as_one(fourbar):
    plan = fourbar.decompose()
    x = [np.linspace(0.3, 2.4, 40_000), np.linspace(-1.0, 1.0, 40_000)]
    serial = [columns(plan.evaluate(xi, np.full_like(xi, 10.0))) for xi in x]
    results = [None, None]

    def run(i):
        results[i] = columns(plan.evaluate(x[i], np.full_like(x[i], 10.0)))

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert same(results[0], serial[0]) and same(results[1], serial[1])


def test_two_threads_sweep_and_analyze_as_one(fourbar, samples):
    five = dyad.load(samples / "five-bar.yaml")
    serial = [columns(fourbar.analyze()), columns(five.sweep())]
    results = [None, None]

    def analyze():
        results[0] = columns(fourbar.analyze())

    def sweep():
        results[1] = columns(five.sweep())

    threads = [threading.Thread(target=analyze), threading.Thread(target=sweep)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert same(results[0], serial[0]) and same(results[1], serial[1])


@pytest.mark.parametrize("compiled", [False, True], ids=["plan", "program"])
def test_python_runs_while_the_engine_evaluates(fourbar, compiled):
    # The main thread notes the time (at most once a millisecond) while another thread
    # evaluates (Plan.evaluate, Program.evaluate). With the GIL held through the C++ call,
    # no note could fall inside the call's middle 80 % (the interpreter hands the GIL over
    # only between bytecodes, every 5 ms); released, the main thread keeps running all along.
    plan = fourbar.decompose()
    evaluator = plan.compile() if compiled else plan
    x = np.linspace(0.3, 2.4, 400_000)
    span = {}

    def run():
        span["start"] = time.perf_counter()
        evaluator.evaluate(x)
        span["end"] = time.perf_counter()

    notes, last = [], 0.0
    t = threading.Thread(target=run)
    t.start()
    while t.is_alive():
        now = time.perf_counter()
        if now - last > 1e-3:
            notes.append(now)
            last = now
    t.join()
    margin = 0.1 * (span["end"] - span["start"])
    inside = [n for n in notes if span["start"] + margin < n < span["end"] - margin]
    assert len(inside) > 10, (len(inside), span["end"] - span["start"])
