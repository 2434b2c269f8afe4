"""The GIL is released while the engine evaluates: Python threads run sweeps and batched
evaluations at the same time, and each gets what it gets alone."""

import threading

import numpy as np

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


def test_python_runs_while_the_engine_evaluates(fourbar):
    # With the GIL held for the whole call, the main thread could not run at all until
    # the evaluation ends; released, it keeps counting while the other thread evaluates.
    plan = fourbar.decompose()
    x = np.linspace(0.3, 2.4, 400_000)
    started = threading.Event()

    def run():
        started.set()
        plan.evaluate(x)

    t = threading.Thread(target=run)
    t.start()
    started.wait()
    ticks = 0
    while t.is_alive():
        ticks += 1
    t.join()
    assert ticks > 1000
