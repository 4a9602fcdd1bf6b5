"""The ``[branches]`` section of a run config: the architecture of programs with ADFs.

Rules:
- ``[branches.adf0]``, ``[branches.adf1]``, ... (in this order, no gaps) and ``[branches.rpb]``
  (the result-producing branch, required once any ADF is declared). Each has ``functions``,
  ``terminals`` (base primitives; the constant's name, e.g. ``vec``; ``argJ`` in ADFs) and
  ``calls`` (ADFs it may call); an ADF also has ``arguments`` (its arity, 0..8).
- Refused, each with the file, the branch and the key: an unknown key or name; an ADF that
  calls itself or a later ADF (the call graph must run from later branches to earlier ones,
  so it has no cycle); ``argJ`` in a branch with fewer than J + 1 arguments (all of them in
  an ADF of arity 0, and in the RPB); a branch with no terminals, or nothing to grow a tree
  above height 0 (no function and no call with arguments); a base set without ADF support.
- Without a ``[branches]`` section a run has single-tree programs, exactly as before.
"""

from __future__ import annotations

from dataclasses import dataclass
from difflib import get_close_matches

from gpvac.errors import ConfigError, ProgramError
from gpvac.primitives.adf import (ADF_BASES, MAX_ADFS, MAX_ARGS, arg_name, branched_set,
                                        call_name)

KEYS = ("arguments", "functions", "terminals", "calls")


@dataclass(frozen=True)
class BranchSpec:
    name: str                 # adf0, adf1, ..., rpb
    arguments: int
    functions: tuple[str, ...]
    terminals: tuple[str, ...]
    calls: tuple[str, ...]

    def to_dict(self) -> dict:
        out = {"functions": list(self.functions), "terminals": list(self.terminals), "calls": list(self.calls)}
        if self.name != "rpb":
            out = {"arguments": self.arguments, **out}
        return out

    @property
    def names(self) -> tuple[str, ...]:
        """Everything this branch grows from: functions, terminals and calls."""
        return self.functions + self.terminals + self.calls


def _names(where: str, key: str, value) -> tuple[str, ...]:
    if not isinstance(value, (list, tuple)) or not all(isinstance(x, str) for x in value):
        raise ConfigError(f"{where}: {key} must be a list of names, e.g. {key} = [\"mow\", \"left\"]")
    if len(set(value)) != len(value):
        raise ConfigError(f"{where}: {key} names {sorted({x for x in value if list(value).count(x) > 1})} twice")
    return tuple(value)


def parse_branches(source: str, data, pset) -> tuple[BranchSpec, ...]:
    """The checked branches of ``[branches]`` for base set ``pset``; () when there are none."""
    if data is None or data == {}:
        return ()
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: [branches] must hold tables [branches.adf0], ..., [branches.rpb]")
    if pset.name not in ADF_BASES:
        raise ConfigError(f"{source}: [branches]: ADFs run only with primitive_set = "
                          f"{' or '.join(repr(b) for b in ADF_BASES)}; the {pset.id} grid kernel and the "
                          f"robot's program executor have no ADF calls (remove the [branches] section)")
    adfs = [n for n in data if n != "rpb"]
    expected = [call_name(k) for k in range(len(adfs))]
    for k, name in enumerate(adfs):
        if name != expected[k]:
            raise ConfigError(f"{source}: [branches.{name}]: ADFs are named adf0, adf1, ... in order "
                              f"(expected [branches.{expected[k]}] here), and the result branch is [branches.rpb]")
    if "rpb" not in data:
        raise ConfigError(f"{source}: [branches]: no [branches.rpb]; the result-producing branch is required")
    if not adfs:
        raise ConfigError(f"{source}: [branches]: only [branches.rpb]; declare at least [branches.adf0] "
                          f"(or remove the section for single-tree programs)")
    if len(adfs) > MAX_ADFS:
        raise ConfigError(f"{source}: [branches]: at most {MAX_ADFS} ADFs, got {len(adfs)}")
    arities = []
    raw = []
    for name in adfs + ["rpb"]:
        where = f"{source}: [branches.{name}]"
        table = data[name]
        if not isinstance(table, dict):
            raise ConfigError(f"{where}: must be a table with {', '.join(KEYS)}")
        for key in table:
            if key not in KEYS or (name == "rpb" and key == "arguments"):
                valid = [k for k in KEYS if name != "rpb" or k != "arguments"]
                near = get_close_matches(key, valid, n=1, cutoff=0.5)
                extra = " (the result-producing branch takes no arguments)" if key == "arguments" else ""
                raise ConfigError(f"{where}: unknown key {key!r}{extra}"
                                  + (f"; did you mean {near[0]!r}?" if near else "")
                                  + f" (valid: {', '.join(valid)})")
        n_args = table.get("arguments", 0)
        if isinstance(n_args, bool) or not isinstance(n_args, int) or not 0 <= n_args <= MAX_ARGS:
            raise ConfigError(f"{where}: arguments = {n_args!r}: expected an integer 0..{MAX_ARGS}")
        if name != "rpb":
            arities.append(n_args)
        raw.append((name, where, n_args, table))
    try:
        branched_set(pset, arities)
    except ProgramError as err:
        raise ConfigError(f"{source}: [branches]: {err}") from None
    base_functions = {p.name for p in pset.functions}
    base_terminals = {p.name for p in pset.terminals} | ({pset.constant.name} if pset.constant else set())
    specs = []
    for b, (name, where, n_args, table) in enumerate(raw):
        functions = _names(where, "functions", table.get("functions", ()))
        terminals = _names(where, "terminals", table.get("terminals", ()))
        calls = _names(where, "calls", table.get("calls", ()))
        args_ok = {arg_name(j) for j in range(n_args)}
        for f in functions:
            if f not in base_functions:
                hint = " (an ADF call goes in calls)" if f.startswith("adf") else ""
                raise ConfigError(f"{where}: functions: {f!r} is not a function of {pset.id}{hint} "
                                  f"(functions: {', '.join(sorted(base_functions))})")
        for t in terminals:
            if t.startswith("arg") and t[3:].isdigit():
                if t not in args_ok:
                    who = ("the result-producing branch takes no arguments" if name == "rpb" else
                           f"{name} has arguments = {n_args}")
                    raise ConfigError(f"{where}: terminals: {t!r}, but {who}; an ARG terminal needs an ADF "
                                      f"with more arguments")
            elif t not in base_terminals:
                raise ConfigError(f"{where}: terminals: {t!r} is not a terminal of {pset.id} "
                                  f"(terminals: {', '.join(sorted(base_terminals))}"
                                  f"{', arg0..' if n_args else ''})")
        for c in calls:
            if c not in expected:
                raise ConfigError(f"{where}: calls: {c!r} is not a declared ADF (declared: {', '.join(expected)})")
            k = expected.index(c)
            if name != "rpb" and k == b:
                raise ConfigError(f"{where}: calls: {name} calls itself; ADFs may not recurse")
            if name != "rpb" and k > b:
                raise ConfigError(f"{where}: calls: {c!r} is a later branch; an ADF may call only the "
                                  f"ADFs before it (so the call graph has no cycle)")
        grow_calls = [c for c in calls if arities[expected.index(c)] > 0]
        if not terminals:
            example = '"mow", "left", "arg0"' if n_args else '"mow", "left"'
            raise ConfigError(f"{where}: terminals is empty; a branch needs at least one terminal "
                              f"(e.g. terminals = [{example}])")
        if not functions and not grow_calls:
            raise ConfigError(f"{where}: functions is empty and it calls no ADF with arguments; trees of "
                              f"height 1 or more cannot be grown (e.g. functions = [\"progn2\"])")
        specs.append(BranchSpec(name, n_args, functions, terminals, calls))
    return tuple(specs)


def branches_to_dict(specs) -> dict:
    return {s.name: s.to_dict() for s in specs}
