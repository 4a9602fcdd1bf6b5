"""The house's size rules, read from the source with ``ast`` (issue 20's targets): no function
over 150 lines outside the numba kernels, no numba kernel with more than 12 parameters, and
the two pages a reader opens first kept short (docs/results.md under 500 lines, README under
200).

Four grid kernels still take more than 12 parameters (their counters and scratch arrays one
by one). They are listed here with their counts so that the list can only shrink: a new wide
kernel, or a listed one that grows, fails; a listed one that is fixed fails too until it is
taken off the list. Grouping their arguments into tuples was tried and kept the results
identical, but cost the table kernel 1.8x to 2.6x on vacuum-2 programs (see notes/house.md),
so they stay as they are until a grouping that keeps the speed is found.
"""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LONGEST_FUNCTION = 150
MOST_KERNEL_PARAMETERS = 12
#: (file, kernel) -> parameters, for the kernels over the bound today. Only shrink it.
WIDE_KERNELS: dict[tuple[str, str], int] = {}


def _is_kernel(node) -> bool:
    """Compiled by numba: decorated with njit/jit (bare, called, or as numba.njit)."""
    for deco in node.decorator_list:
        target = deco.func if isinstance(deco, ast.Call) else deco
        name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
        if name in ("njit", "jit", "generated_jit", "vectorize", "guvectorize"):
            return True
    return False


def _parameters(node) -> int:
    a = node.args
    return (len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs)
            + (a.vararg is not None) + (a.kwarg is not None))


def _functions():
    for path in sorted((ROOT / "gpvac").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), rel)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield rel, node


def test_the_checks_see_the_kernels():
    kernels = [(rel, n.name) for rel, n in _functions() if _is_kernel(n)]
    assert len(kernels) > 30
    assert ("gpvac/sim/_kernels.py", "run_vacuum") in kernels


def test_no_function_outside_the_kernels_is_over_150_lines():
    long = [f"{rel}:{n.lineno} {n.name} ({n.end_lineno - n.lineno + 1} lines)"
            for rel, n in _functions() if not _is_kernel(n) and n.end_lineno - n.lineno + 1 > LONGEST_FUNCTION]
    assert long == [], "split these by what they do: " + "; ".join(long)


def test_no_kernel_takes_more_than_12_parameters_beyond_the_listed_four():
    wide = {(rel, n.name): _parameters(n) for rel, n in _functions()
            if _is_kernel(n) and _parameters(n) > MOST_KERNEL_PARAMETERS}
    assert wide == WIDE_KERNELS, ("kernels over 12 parameters changed; give a kernel a few structured "
                                  "arguments, and take a fixed one off WIDE_KERNELS")


def test_the_results_page_and_readme_stay_short():
    results = len((ROOT / "docs" / "results.md").read_text(encoding="utf-8").splitlines())
    readme = len((ROOT / "README.md").read_text(encoding="utf-8").splitlines())
    assert results < 500, f"docs/results.md has {results} lines; move history to docs/history.md"
    assert readme < 200, f"README.md has {readme} lines; move long explanations to docs/"
