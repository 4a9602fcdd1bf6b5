"""Declarative primitive tables: each primitive is defined once, here, with everything the
rest of gpvac needs (DEAP registration, numba opcode, documentation, robot meaning)."""

from __future__ import annotations

from dataclasses import dataclass

MOTOR, SENSOR, CONTROL, VALUE = "motor", "sensor", "control", "value"


@dataclass(frozen=True)
class Primitive:
    """One primitive of a primitive set.

    ``kind`` is ``motor`` (an action: costs one unit of the action budget), ``sensor``
    (an if-then-else branch on a reading), ``control`` (sequencing) or ``value``.
    ``robot`` says what the primitive means on the real Pioneer; the behavior compiler reads it.
    """

    name: str
    arity: int
    opcode: int
    kind: str
    doc: str
    robot: str


@dataclass(frozen=True)
class ConstantSpec:
    """An ephemeral random constant (Koza's ERC): written ``name(i,j)`` in program text."""

    name: str
    dims: int
    low: int
    high: int  # inclusive
    opcode: int
    doc: str


#: The speed guards a vacuum program runs under on the robot (``PrimitiveSet.guard``): the
#: sonar fan alone, or the full guard that also reads the front light modules, remembers
#: wheel stalls and recalls the last seconds of echoes (``Avoid(lights, bumps, recall)``);
#: under the full guard ``goto_uncleaned``'s lanes through doors run near their middle.
GUARDS = ("sonar", "full")


def check_guard(guard: str) -> str:
    """``guard`` if it is one of :data:`GUARDS`; ValueError naming the choices otherwise."""
    if guard not in GUARDS:
        raise ValueError(f"guard must be one of {', '.join(map(repr, GUARDS))}, got {guard!r}")
    return guard


@dataclass(frozen=True)
class PrimitiveSet:
    """A versioned pool of primitives, e.g. ``vacuum-1``.

    ``guard`` (:data:`GUARDS`) is the speed guard its programs run under on the robot; it is
    part of the set, so a program runs the same way wherever it goes (simulate, compare,
    deploy, the situated kernel) with nothing else to pass."""

    name: str
    version: int
    primitives: tuple[Primitive, ...]
    doc: str
    constant: ConstantSpec | None = None
    guard: str = "sonar"

    def __post_init__(self):
        check_guard(self.guard)
        names = [p.name for p in self.primitives]
        codes = [p.opcode for p in self.primitives]
        if self.constant is not None:
            names.append(self.constant.name)
            codes.append(self.constant.opcode)
        if len(set(names)) != len(names) or len(set(codes)) != len(codes):
            raise ValueError(f"primitive set {self.name}: duplicate names or opcodes")
        object.__setattr__(self, "_by_name", {p.name: p for p in self.primitives})

    @property
    def id(self) -> str:
        return f"{self.name}-{self.version}"

    def __getitem__(self, name: str) -> Primitive:
        return self._by_name[name]

    def __contains__(self, name: str) -> bool:
        return name in self._by_name

    @property
    def terminals(self) -> tuple[Primitive, ...]:
        return tuple(p for p in self.primitives if p.arity == 0)

    @property
    def functions(self) -> tuple[Primitive, ...]:
        return tuple(p for p in self.primitives if p.arity > 0)

    def names(self) -> list[str]:
        return [p.name for p in self.primitives]
