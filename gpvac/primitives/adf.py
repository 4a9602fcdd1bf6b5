"""Programs with automatically defined functions (Koza, Genetic Programming II): one tree.

Rules:
- A program with ADFs is written as one s-expression whose root is ``branches``:
  ``branches(ADF0 body, ADF1 body, ..., result-producing body)``. The ADFs come first, in
  order, and the result-producing branch (RPB) last, as in Koza's ``(progn (defun ...) ...
  (values ...))``. So it is read by the same parser (no eval), formatted by the same
  formatter, and encoded by the same encoder as a single tree.
- ``adfK`` calls ADF K with its arguments (a terminal when K takes none); ``argJ`` is the
  J-th argument of the ADF whose body it is in.
- What a reader accepts: ``branches`` only at the root, with one body per branch; a body of
  ADF K calls only ADFs before it (no recursion, no forward call), uses ``argJ`` only for
  J below its arity; the RPB uses no ``argJ``. Which primitives each branch may *grow* is the
  run config's business (``[branches]``), checked when a checkpoint is read back.
- The set of such programs over a base set is named ``BASE.adfs.A0.A1...`` (e.g.
  ``lawnmower-1.adfs.0.1``: two ADFs, of arity 0 and 1); the name alone rebuilds the set.
- Only the lawnmower set has ADFs: the vacuum grid kernel and the robot's program executor
  have no ADF calls, so a vacuum set with ADFs is refused wherever it is named.
"""

from __future__ import annotations

from dataclasses import dataclass

from gpvac.errors import ProgramError
from gpvac.primitives._table import CONTROL, Primitive, PrimitiveSet

ROOT_NAME = "branches"
ROOT_OPCODE = 40
CALL_OPCODE = 41   # adfK is CALL_OPCODE + K
ARG_OPCODE = 50    # argJ is ARG_OPCODE + J
MAX_ADFS = 8
MAX_ARGS = 8
#: Base sets whose kernels run ADF calls.
ADF_BASES = ("lawnmower",)
_TAG = ".adfs."


def call_name(k: int) -> str:
    return f"adf{k}"


def arg_name(j: int) -> str:
    return f"arg{j}"


@dataclass(frozen=True)
class BranchedSet(PrimitiveSet):
    """A base set plus ``branches``, ``adfK`` calls and ``argJ`` arguments."""

    base: PrimitiveSet | None = None
    arities: tuple[int, ...] = ()

    @property
    def id(self) -> str:
        return f"{self.base.id}{_TAG}{'.'.join(str(a) for a in self.arities)}"

    @property
    def n_branches(self) -> int:
        return len(self.arities) + 1

    def branch_names(self) -> list[str]:
        return [call_name(k) for k in range(len(self.arities))] + ["rpb"]

    def check_program(self, program, text: str = "") -> None:
        check_branched(program, self)


_BUILT: dict[tuple, BranchedSet] = {}


def branched_set(base: PrimitiveSet, arities) -> BranchedSet:
    """The set of programs over ``base`` with ADFs of the given arities (cached)."""
    arities = tuple(int(a) for a in arities)
    found = _BUILT.get((base.id, arities))
    if found is not None:
        return found
    label = f"{base.id}{_TAG}{'.'.join(str(a) for a in arities)}"
    if base.name not in ADF_BASES:
        raise ProgramError(f"primitive set {label}: ADFs run only on the {', '.join(ADF_BASES)} set; the "
                           f"{base.name} grid kernel and the robot's program executor have no ADF calls")
    if not 1 <= len(arities) <= MAX_ADFS:
        raise ProgramError(f"primitive set {label}: between 1 and {MAX_ADFS} ADFs, got {len(arities)}")
    if any(not 0 <= a <= MAX_ARGS for a in arities):
        raise ProgramError(f"primitive set {label}: an ADF takes 0 to {MAX_ARGS} arguments")
    extra = [Primitive(ROOT_NAME, len(arities) + 1, ROOT_OPCODE, CONTROL,
                       "The program: ADF bodies in order, then the result-producing branch.",
                       "None: programs with ADFs run only in the grid simulator.")]
    extra += [Primitive(call_name(k), a, CALL_OPCODE + k, CONTROL,
                        f"Call ADF {k} with {a} argument(s) (evaluated first, left to right); returns "
                        f"the value of its body.", "None.") for k, a in enumerate(arities)]
    extra += [Primitive(arg_name(j), 0, ARG_OPCODE + j, CONTROL,
                        f"The value of argument {j} of the ADF being run.", "None.")
              for j in range(max(arities))]
    pset = BranchedSet(name=base.name, version=base.version, primitives=base.primitives + tuple(extra),
                       doc=f"{base.doc} With ADFs of arities {arities}.", constant=base.constant,
                       guard=base.guard, base=base, arities=arities)
    _BUILT[(base.id, arities)] = pset
    return pset


def split_set_id(name: str) -> tuple[str, tuple[int, ...]] | None:
    """``BASE.adfs.A0.A1`` -> ``(BASE, (A0, A1))``; None when ``name`` is no such id (the
    registry, :func:`gpvac.primitives.registry.get_primitive_set`, builds the set)."""
    if _TAG not in name:
        return None
    base_id, _, tail = name.partition(_TAG)
    try:
        arities = tuple(int(x) for x in tail.split("."))
    except ValueError:
        raise ProgramError(f"primitive set {name!r}: expected BASE.adfs.A0.A1... with integer arities") from None
    return base_id, arities


def branch_spans(nodes) -> list[tuple[int, int]]:
    """(start, end) of each branch body in the nodes of a ``branches(...)`` program."""
    spans, i = [], 1
    while i < len(nodes):
        start, need = i, 1
        while need:
            need += nodes[i].arity - 1
            i += 1
        spans.append((start, i))
    return spans


def check_branched(program, pset: BranchedSet) -> None:
    """Refuse a program that a reader of ``pset`` programs could not run (ProgramError)."""
    nodes = program.nodes
    if not nodes or nodes[0].name != ROOT_NAME:
        raise ProgramError(f"a {pset.id} program starts with {ROOT_NAME}(ADF bodies..., result branch)")
    names = pset.branch_names()
    for b, (start, end) in enumerate(branch_spans(nodes)):
        is_rpb = b == len(names) - 1
        arity = 0 if is_rpb else pset.arities[b]
        for node in nodes[start:end]:
            if node.name == ROOT_NAME:
                raise ProgramError(f"branch {names[b]}: {ROOT_NAME} may only be the program's root")
            if node.name.startswith("adf") and node.name[3:].isdigit():
                k = int(node.name[3:])
                if not is_rpb and k == b:
                    raise ProgramError(f"branch {names[b]} calls itself: ADFs may not recurse")
                if not is_rpb and k > b:
                    raise ProgramError(f"branch {names[b]} calls {node.name}, a later branch: an ADF may "
                                       f"call only the ADFs before it")
            elif node.name.startswith("arg") and node.name[3:].isdigit():
                j = int(node.name[3:])
                if j >= arity:
                    owner = "the result-producing branch takes no arguments" if is_rpb else \
                        f"{names[b]} takes {arity} argument(s)"
                    raise ProgramError(f"branch {names[b]} uses {node.name}, but {owner}")


def branch_subset(pset: BranchedSet, branch: int, names) -> PrimitiveSet:
    """The primitives one branch grows from: ``names`` out of ``pset`` (base primitives, the
    constant's name, ``adfK`` calls, ``argJ``), as a set of its own (not registered)."""
    label = pset.branch_names()[branch]
    prims = tuple(pset[n] for n in names if n in pset)
    constant = pset.constant if pset.constant is not None and pset.constant.name in names else None
    return PrimitiveSet(name=f"{pset.base.name}_{label}", version=pset.version, primitives=prims,
                        doc=f"Branch {label} of {pset.id}.", constant=constant, guard=pset.guard)
