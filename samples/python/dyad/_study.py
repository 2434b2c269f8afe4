"""Design studies: a function of design parameters → a model variant → the quantities
wanted, mapped over a table of designs with dask.distributed (or serially).

One row per design: the design's own columns, then ``status`` ("ok", the first problem's
status such as "cannot-assemble" or "dead-point", "invalid-design" when the variant cannot
be built, "error" when a user function raised), ``problem`` (its description, "" when ok),
``assembles`` (every step of the motion solved), ``steps``, ``failed_steps``,
``peak_effort.A`` and ``dead_points.A`` per actuator, ``peak_reaction.J`` per joint (the
largest |force| over the solved steps and every actuator), and the columns of the
optional ``quantities`` function. A bad design never stops the study.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence

from ._dyad import Analysis, Mechanism, ModelError

Variant = Callable[[Mechanism, Mapping[str, Any]], Mechanism]
Quantities = Callable[[Mechanism, Analysis], Mapping[str, Any]]


def points_variant(model: Mechanism, design: Mapping[str, Any]) -> Mechanism:
    """The default variant: columns ``P.x`` and ``P.y`` move point P (a missing one keeps
    its drawn coordinate); any other column is an error of the design."""
    moves: dict[str, list[float]] = {}
    drawn = model.points
    for key, value in design.items():
        name, _, axis = str(key).rpartition(".")
        if axis not in ("x", "y") or name not in drawn:
            raise KeyError(f"design column '{key}' is not a point coordinate 'P.x' or 'P.y' of '{model.name}'")
        position = moves.setdefault(name, list(drawn[name]))
        position[0 if axis == "x" else 1] = float(value)
    return model.with_points({name: tuple(xy) for name, xy in moves.items()})


def evaluate(
    model: Mechanism,
    design: Mapping[str, Any],
    variant: Optional[Variant] = None,
    quantities: Optional[Quantities] = None,
    actuators: Optional[Sequence[str]] = None,
) -> dict[str, Any]:
    """One design's row (see the module's documentation)."""
    row: dict[str, Any] = dict(design)
    try:
        mechanism = (variant or points_variant)(model, design)
        analysis = mechanism.analyze(actuators)
    except (ModelError, ValueError, KeyError, TypeError, IndexError) as error:
        text = error.args[0] if isinstance(error, KeyError) and error.args else str(error)
        row.update(status="invalid-design", problem=str(text), assembles=False)
        return row
    row.update(analysis.summary())
    if quantities is not None:
        try:
            row.update(quantities(mechanism, analysis))
        except Exception as error:  # a user function's failure is this design's status
            row.update(status="error", problem=f"{type(error).__name__}: {error}")
    return row


def _evaluate_batch(model, designs, variant, quantities, actuators):
    return [evaluate(model, d, variant, quantities, actuators) for d in designs]


def _records(designs: Any) -> tuple[list[dict[str, Any]], Any]:
    """The designs as dicts, and the index of the result (a DataFrame's own)."""
    if hasattr(designs, "to_dict") and hasattr(designs, "index"):
        return designs.to_dict("records"), designs.index
    records = [dict(d) for d in designs]
    return records, None


def study(
    model: Mechanism,
    designs: Any,
    variant: Optional[Variant] = None,
    *,
    quantities: Optional[Quantities] = None,
    actuators: Optional[Sequence[str]] = None,
    scheduler: Optional[str] = None,
    client: Any = None,
    n_workers: int = 2,
    batch_size: Optional[int] = None,
):
    """Evaluate every design (a pandas.DataFrame or a list of dicts, one design per row)
    and return a pandas.DataFrame with one row per design, in order.

    ``variant(model, design)`` builds the design's Mechanism (default: ``points_variant``,
    columns ``P.x``/``P.y``); ``quantities(mechanism, analysis)`` adds columns.
    Where it runs: ``scheduler="serial"`` in this process; a dask.distributed ``client``;
    a ``scheduler`` address ("tcp://host:8786") to connect to; by default an in-process
    ``LocalCluster`` of ``n_workers`` single-threaded worker processes, closed at the end.
    Designs go to the workers in batches of ``batch_size`` (default: about four batches
    per worker).
    """
    import pandas

    records, index = _records(designs)
    if scheduler == "serial":
        rows = _evaluate_batch(model, records, variant, quantities, actuators)
        return pandas.DataFrame(rows, index=index)
    owned: list[Any] = []
    try:
        if client is None:
            from distributed import Client, LocalCluster

            if scheduler is None:
                cluster = LocalCluster(
                    n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None
                )
                owned.append(cluster)
                client = Client(cluster)
            else:
                client = Client(scheduler)
            owned.insert(0, client)
        workers = max(1, len(client.scheduler_info().get("workers", {})) or n_workers)
        size = batch_size or max(1, math.ceil(len(records) / (4 * workers)))
        batches = [records[i : i + size] for i in range(0, len(records), size)]
        shared = client.scatter(model, broadcast=True)
        futures = [
            client.submit(_evaluate_batch, shared, batch, variant, quantities, actuators, pure=False)
            for batch in batches
        ]
        rows = [row for batch in client.gather(futures) for row in batch]
    finally:
        for resource in owned:
            resource.close()
    return pandas.DataFrame(rows, index=index)


def grid(**axes: Iterable[float]):
    """Every combination of the given values as a pandas.DataFrame: grid(a=[1, 2], b=[3, 4])."""
    import itertools

    import pandas

    names = list(axes)
    values = [list(v) for v in axes.values()]
    return pandas.DataFrame([dict(zip(names, combo)) for combo in itertools.product(*values)], columns=names)
