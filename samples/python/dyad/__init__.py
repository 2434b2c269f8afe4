"""dyad: planar mechanism analysis by Assur group decomposition.

Load a model, make variants of it, decompose it into Assur groups, find the joints whose
reactions depend on the actuator, and analyse the motion; results are NumPy columns that
``pandas.DataFrame`` takes as they are::

    import dyad, pandas
    m = dyad.load("samples/fourbar.yaml")
    a = m.analyze()
    df = pandas.DataFrame(a.columns())
    df[["motor.effort", "cylinder.effort"]].abs().max()

``plan.compile(...)`` turns a plan into a ``dyad.Program`` for chosen outputs;
``dyad.study(...)`` maps a design function over a table of designs on Dask. See docs/python.md.
"""

from ._dyad import (
    Analysis,
    Conditioning,
    Group,
    Location,
    Mechanism,
    ModelError,
    PairComparison,
    Plan,
    Program,
    Table,
    compile,
    conditioning,
    decompose,
    load,
    loads,
    pair_conditioning,
)
from ._study import evaluate as evaluate_design, grid, points_variant, study

__all__ = [
    "Analysis",
    "Conditioning",
    "Group",
    "Location",
    "Mechanism",
    "ModelError",
    "PairComparison",
    "Plan",
    "Program",
    "Table",
    "compile",
    "conditioning",
    "decompose",
    "load",
    "loads",
    "pair_conditioning",
    "evaluate_design",
    "grid",
    "points_variant",
    "study",
]
