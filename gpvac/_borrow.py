"""Borrowed arrays: views that numba's reference counting passes over.

Each time numba code binds an array to a variable, passes it to a function it has not inlined
or takes it out of a tuple, it adds one to the array's reference count and later takes one off,
both with atomic instructions. The drive-loop kernels do that a few hundred times per control
cycle, and it cost them about a third of their time: under perf, 29 % of all samples of
``benchmarks/bench_situated.py``'s kernel run were in ``NRT_incref`` and ``NRT_decref``.

:func:`borrow` gives back the same array (the same data, shape and strides) without its memory
owner, the meminfo. numba skips reference counting for an array with no owner, so a borrowed
view costs nothing to pass around. It is safe only while something else keeps the array
alive. Borrow a kernel's own arguments, which its caller holds for the whole call. An array the
kernel allocates must go into a tuple that the kernel passes to :func:`keep` as its last step.
Called from Python (or with ``NUMBA_DISABLE_JIT=1``), :func:`borrow` returns the array itself.
"""

from __future__ import annotations

from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic, overload


def borrow(arr):
    """``arr`` without its owner, in numba code (see the module docstring); ``arr`` in Python."""
    return arr


@intrinsic
def _without_owner(typingctx, arr):
    def codegen(context, builder, signature, args):
        src = context.make_array(arr)(context, builder, value=args[0])
        out = context.make_array(arr)(context, builder)
        out.meminfo = cgutils.get_null_value(out.meminfo.type)
        out.parent = cgutils.get_null_value(out.parent.type)
        out.nitems = src.nitems
        out.itemsize = src.itemsize
        out.data = src.data
        out.shape = src.shape
        out.strides = src.strides
        return out._getvalue()

    return arr(arr), codegen


@overload(borrow)
def _borrow_numba(arr):
    if isinstance(arr, types.Array):
        return lambda arr: _without_owner(arr)
    return None


@njit(cache=True)
def keep(owners):
    """A use of ``owners`` (a tuple of arrays) at this point. The arrays stay alive up to here,
    and so do the views that :func:`borrow` took of them. Call it last in the kernel that
    borrowed them."""
    return len(owners)
