"""Program text: the s-expression DEAP prints, e.g. ``prog2(if_obstacle_ahead(turn_right, forward), forward)``.

Rules:
- Read by our own parser, never by ``eval``, ``gp.compile`` or ``PrimitiveTree.from_string``:
  the only tokens are names, integers, parentheses and commas; a name must be a primitive of
  the set, so no text can reach Python.
- A function is written ``name(arg, arg, ...)`` with exactly its arity; a terminal is a bare
  name; a constant is ``vec(i,j)`` (sets that have one).
- Whitespace, newlines and ``;`` comments (to the end of the line) are ignored.
- Nesting deeper than ``MAX_DEPTH`` (200) is refused, as is any text after the program.
- ``format_program(parse_program(t))`` is the canonical text; canonical text round-trips exactly.
- A program file may start with a ``; primitive-set: vacuum-1`` header line.
- A program with ADFs is one tree, ``branches(adf0 body, ..., result branch)``, over the set
  ``BASE.adfs.A0.A1...`` (``gpvac.primitives.adf``); the parser also checks its calls.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from gpvac.errors import ProgramError
from gpvac.primitives._table import PrimitiveSet
from gpvac.primitives.registry import get_primitive_set

MAX_DEPTH = 200
_TOKEN = re.compile(r"\s*(?:(;[^\n]*)|([A-Za-z_][A-Za-z0-9_]*)|(-?\d+)|([(),]))", re.ASCII)
_SPACE = re.compile(r"\s*")
_HEADER = re.compile(r"^\s*;\s*primitive-set\s*:\s*([A-Za-z0-9_.-]+)\s*$", re.MULTILINE)


def prefix_height(arities) -> int:
    """The height of a tree given its nodes' arities in prefix order (0 or None: a leaf), the
    root being depth 0 (DEAP's convention): the walk of
    :func:`gpvac.primitives.node_ids.height_step` in plain Python, for
    one tree at a time (``Program.height``, a DEAP branch's height)."""
    left: list[int] = []  # per open call, the arguments still to finish
    best = 0
    for a in arities:
        if a:
            left.append(a)
            if len(left) > best:
                best = len(left)
            continue
        while left:
            left[-1] -= 1
            if left[-1]:
                break
            left.pop()
    return best


@dataclass(frozen=True)
class Node:
    """A program node: a primitive name and its arity, or a constant with its ``value``."""

    name: str
    arity: int
    value: tuple[int, ...] | None = None


@dataclass(frozen=True)
class Program:
    """A program as a prefix sequence of nodes, tied to its primitive set."""

    pset: PrimitiveSet
    nodes: tuple[Node, ...]

    def __str__(self) -> str:
        return format_program(self)

    def __len__(self) -> int:
        return len(self.nodes)

    @cached_property
    def codes(self) -> np.ndarray:
        """The opcodes in prefix order (int16, read-only), computed once per Program: a batch
        of Programs encodes by concatenating them (``gpvac.primitives.encode_programs``)."""
        pset = self.pset
        const = pset.constant
        out = np.fromiter((const.opcode if n.value is not None else pset[n.name].opcode
                           for n in self.nodes), np.int16, len(self.nodes))
        out.flags.writeable = False
        return out

    @cached_property
    def ends(self) -> np.ndarray:
        """For every node, one past the last node of its subtree, relative to the root (int32,
        read-only)."""
        n = len(self.nodes)
        out = np.empty(n, dtype=np.int32)
        stack: list[int] = []  # ends of the subtrees to the right, the nearest last
        for i in range(n - 1, -1, -1):
            a = self.nodes[i].arity
            if a == 0:
                end = i + 1
            else:
                end = stack[-a]
                del stack[-a:]
            out[i] = end
            stack.append(end)
        out.flags.writeable = False
        return out

    @cached_property
    def consts(self) -> np.ndarray:
        """(n_nodes, 2) int16: each constant node's value, zeros elsewhere (read-only)."""
        out = np.zeros((len(self.nodes), 2), dtype=np.int16)
        if self.pset.constant is not None:
            for i, node in enumerate(self.nodes):
                if node.value is not None:
                    out[i, :len(node.value)] = node.value
        out.flags.writeable = False
        return out

    @property
    def height(self) -> int:
        """Depth of the deepest node, the root being depth 0 (DEAP's convention)."""
        return prefix_height(node.arity for node in self.nodes)


def _tokens(text: str):
    pos, end = 0, len(text)
    while True:
        pos = _SPACE.match(text, pos).end()
        if pos >= end:
            return
        m = _TOKEN.match(text, pos)
        if m is None:
            raise ProgramError(f"unexpected character {text[pos]!r}", pos, text)
        if m.group(1) is None:
            kind = "name" if m.group(2) else "int" if m.group(3) else m.group(4)
            yield kind, m.group(m.lastindex), m.start(m.lastindex)
        pos = m.end()


def parse_program(text: str, pset: PrimitiveSet | str) -> Program:
    """Parse program text for ``pset``; a :class:`ProgramError` with the position otherwise."""
    if isinstance(pset, str):
        pset = get_primitive_set(pset)
    toks = list(_tokens(text))
    if not toks:
        raise ProgramError("empty program text", 0, text)
    nodes: list[Node] = []
    i = 0

    def expect(kind: str, what: str):
        nonlocal i
        if i >= len(toks):
            raise ProgramError(f"expected {what} but the text ended", len(text), text)
        tk = toks[i]
        if tk[0] != kind:
            raise ProgramError(f"expected {what}, found {tk[1]!r}", tk[2], text)
        i += 1
        return tk

    def expr(depth: int):
        nonlocal i
        kind, word, pos = expect("name", "a primitive name")
        if depth > MAX_DEPTH:
            raise ProgramError(f"program nests deeper than {MAX_DEPTH} levels", pos, text)
        const = pset.constant
        if const is not None and word == const.name:
            expect("(", f"'(' after {word}")
            values = []
            for k in range(const.dims):
                if k:
                    expect(",", "','")
                _, num, npos = expect("int", "an integer")
                v = int(num)
                if not const.low <= v <= const.high:
                    raise ProgramError(f"{word} component {v} outside {const.low}..{const.high}", npos, text)
                values.append(v)
            expect(")", f"')' closing {word}")
            nodes.append(Node(word, 0, tuple(values)))
            return
        if word not in pset:
            hint = ("; a program with ADFs needs a header naming its set, e.g. "
                    "'; primitive-set: lawnmower-1.adfs.0.1'" if word == "branches" else "")
            raise ProgramError(
                f"unknown primitive {word!r} for primitive set {pset.id} "
                f"(known: {', '.join(pset.names())}){hint}", pos, text)
        prim = pset[word]
        nodes.append(Node(word, prim.arity))
        has_args = i < len(toks) and toks[i][0] == "("
        if prim.arity == 0:
            if has_args:
                raise ProgramError(f"{word} is a terminal and takes no arguments", toks[i][2], text)
            return
        if not has_args:
            raise ProgramError(f"{word} needs {prim.arity} arguments in parentheses", pos, text)
        i += 1
        for k in range(prim.arity):
            if k:
                if i < len(toks) and toks[i][0] == ")":
                    raise ProgramError(f"{word} takes {prim.arity} arguments, got {k}", toks[i][2], text)
                expect(",", f"',' before argument {k + 1} of {word}")
            expr(depth + 1)
        if i < len(toks) and toks[i][0] == ",":
            raise ProgramError(f"{word} takes {prim.arity} arguments, got more", toks[i][2], text)
        expect(")", f"')' closing {word}")

    expr(0)
    if i != len(toks):
        raise ProgramError(f"unexpected text after the program: {toks[i][1]!r}", toks[i][2], text)
    program = Program(pset, tuple(nodes))
    program.codes  # noqa: B018  (a parsed program keeps its opcode arrays: encoding costs nothing)
    program.ends  # noqa: B018
    check = getattr(pset, "check_program", None)  # sets with ADFs: calls and arguments in place
    if check is not None:
        check(program, text)
    return program


def format_program(program: Program) -> str:
    """The canonical text of a program (DEAP's ``str(tree)`` format)."""
    out: list[str] = []
    open_calls: list[list[int]] = []  # [arguments written so far, arity] per unfinished call
    for node in program.nodes:
        if open_calls and open_calls[-1][0] > 0:
            out.append(", ")
        if node.value is not None:
            out.append(f"{node.name}({','.join(str(v) for v in node.value)})")
        else:
            out.append(node.name)
        if node.arity:
            out.append("(")
            open_calls.append([0, node.arity])
            continue
        while open_calls:
            open_calls[-1][0] += 1
            if open_calls[-1][0] < open_calls[-1][1]:
                break
            out.append(")")
            open_calls.pop()
    return "".join(out)


def program_file_text(program: Program, comment: str | None = None) -> str:
    lines = [f"; primitive-set: {program.pset.id}"]
    if comment:
        lines += [f"; {line}" for line in comment.splitlines()]
    lines.append(format_program(program))
    return "\n".join(lines) + "\n"


def load_program_file(path: str | Path, pset: PrimitiveSet | str | None = None) -> Program:
    """Read a program file; its header names the primitive set unless ``pset`` is given."""
    from gpvac.inputs import read_text

    path = Path(path)
    text = read_text(path, "program", ProgramError)
    header = _HEADER.search(text)
    if header:
        named = get_primitive_set(header.group(1))
        if header.group(1) != named.id and header.group(1) != named.name:
            raise ProgramError(f"{path}: unknown primitive-set version {header.group(1)!r}")
        if pset is not None:
            want = get_primitive_set(pset) if isinstance(pset, str) else pset
            if want.id != named.id:
                raise ProgramError(f"{path}: written for {named.id}, but {want.id} was asked for")
        pset = named
    elif pset is None:
        pset = get_primitive_set("vacuum")
    try:
        return parse_program(text, pset)
    except ProgramError as err:
        raise ProgramError(f"{path}: {err}") from None
