"""Type stubs of the extension module dyad._dyad (re-exported by dyad)."""

from os import PathLike
from typing import Mapping, Optional, Sequence, Union

import numpy
import numpy.typing

Actuators = Optional[Union[str, Sequence[str]]]

class Location:
    """Where an element stands in a model file (1-based; 0 = unknown)."""

    @property
    def file(self) -> str: ...
    @property
    def line(self) -> int: ...
    @property
    def column(self) -> int: ...

class ModelError(ValueError):
    """A model that cannot be used: str(e) is 'FILE:LINE:COL: ELEMENT: PROBLEM'."""

    where: Location
    element: str
    problem: str

class Table:
    """Named columns, one row per step or configuration (float64 with NaN where not
    computed; str for status and problem): read-only NumPy views of the C++ results."""

    def __len__(self) -> int: ...
    @property
    def names(self) -> list[str]: ...
    def __contains__(self, name: str) -> bool: ...
    def __getitem__(self, name: str) -> numpy.typing.NDArray[numpy.float64] | numpy.typing.NDArray[numpy.str_]: ...
    def columns(self) -> dict[str, numpy.ndarray]: ...

class Group:
    """One group of a plan in solving order."""

    kind: str
    assur_class: int
    solver: str
    branch: int
    label: str
    links: list[str]
    joints: list[str]
    internal_joints: list[str]
    external_joints: list[str]
    drivers: list[str]
    depends_on: list[int]

class Conditioning:
    """Conditioning and non-conditioning joints of an actuator (set) in a plan."""

    actuators: list[str]
    acted_links: list[str]
    conditioning: list[str]
    non_conditioning: list[str]

class PairComparison:
    """Two actuator sets compared over the sweep."""

    first: str
    second: str
    predicted_conditioning: list[str]
    @property
    def max_difference(self) -> dict[str, float]: ...
    scale: float

class Plan:
    """The decomposition of a mechanism with its actuators."""

    @property
    def mechanism(self) -> Mechanism: ...
    @property
    def method(self) -> str: ...
    @property
    def actuators(self) -> list[str]: ...
    @property
    def groups(self) -> list[Group]: ...
    def conditioning(self, acted: Actuators = None) -> Conditioning: ...
    def evaluate(
        self,
        x: numpy.typing.ArrayLike,
        xd: Optional[numpy.typing.ArrayLike] = None,
        xdd: Optional[numpy.typing.ArrayLike] = None,
    ) -> Table: ...
    def compile(
        self,
        *,
        outputs: Optional[str] = None,
        reactions: Optional[Union[str, Sequence[str]]] = None,
        points: Optional[Union[str, Sequence[str]]] = None,
    ) -> Program: ...

class Program:
    """A plan compiled for chosen outputs; immutable, shared by threads."""

    @property
    def plan(self) -> Plan: ...
    @property
    def name(self) -> str: ...
    @property
    def outputs(self) -> str: ...
    @property
    def reactions(self) -> list[str]: ...
    @property
    def points(self) -> list[str]: ...
    @property
    def computes_forces(self) -> bool: ...
    @property
    def kernels(self) -> list[str]: ...
    def evaluate(
        self,
        x: numpy.typing.ArrayLike,
        xd: Optional[numpy.typing.ArrayLike] = None,
        xdd: Optional[numpy.typing.ArrayLike] = None,
    ) -> Table: ...

class Analysis(Table):
    """Every step's quantities, plus the plans, conditioning and pair comparisons."""

    @property
    def sets(self) -> list[str]: ...
    @property
    def motion_plan(self) -> Plan: ...
    @property
    def plans(self) -> dict[str, Plan]: ...
    @property
    def conditioning(self) -> dict[str, Conditioning]: ...
    @property
    def pairs(self) -> list[PairComparison]: ...
    def summary(self) -> dict[str, Union[int, float, bool, str]]: ...

class Mechanism:
    """An immutable planar mechanism as drawn, with its actuators and motion (picklable)."""

    @property
    def name(self) -> str: ...
    @property
    def source_file(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def length_scale(self) -> float: ...
    @property
    def analysis(self) -> str: ...
    @property
    def gravity(self) -> tuple[float, float]: ...
    @property
    def points(self) -> dict[str, tuple[float, float]]: ...
    @property
    def links(self) -> list[str]: ...
    @property
    def joints(self) -> list[str]: ...
    @property
    def actuators(self) -> list[str]: ...
    @property
    def motion(self) -> dict: ...
    def with_points(self, moves: Mapping[str, Sequence[float]]) -> Mechanism: ...
    def decompose(self, actuators: Actuators = None, method: str = "plan") -> Plan: ...
    def conditioning(self, actuators: Actuators = None) -> Conditioning: ...
    def pair_conditioning(self, a: Union[str, Sequence[str]], b: Union[str, Sequence[str]]) -> list[str]: ...
    def sweep(
        self,
        *,
        max_angle_step: float = ...,
        max_length_step: float = ...,
        max_halvings: int = ...,
        max_predicted_turn: float = ...,
    ) -> Table: ...
    def analyze(self, actuators: Actuators = None, method: str = "plan") -> Analysis: ...

def load(path: Union[str, PathLike[str]]) -> Mechanism: ...
def loads(text: str, source: str = "<string>") -> Mechanism: ...
def decompose(mechanism: Mechanism, actuators: Actuators = None, method: str = "plan") -> Plan: ...
def compile(
    mechanism: Mechanism,
    plan: Plan,
    *,
    outputs: Optional[str] = None,
    reactions: Optional[Union[str, Sequence[str]]] = None,
    points: Optional[Union[str, Sequence[str]]] = None,
) -> Program: ...
def conditioning(plan: Plan, acted: Actuators = None) -> Conditioning: ...
def pair_conditioning(plan_a: Plan, plan_b: Plan) -> list[str]: ...
