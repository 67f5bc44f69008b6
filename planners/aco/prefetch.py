"""`prefetch(array, index)`: a hint to the CPU to bring the cache line of array[index] in, for
compiled code (LLVM's llvm.prefetch: a read, kept in every cache level). It changes no value.

The walk's next cell is a random choice, so the line of its weights cannot be loaded before the
choice is made and an ant step on a map larger than the caches waits for it; asking for the
lines of every open candidate while the choice is computed overlaps those waits (docs/aco.md,
"Memory layout of a step"). An index past the array is harmless: a prefetch never faults.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

_READ = 0  # llvm.prefetch's rw argument
_KEEP_IN_ALL_CACHES = 3  # its locality argument
_DATA = 1  # its cache-type argument


@intrinsic
def prefetch(typingctx, array, index):
    def codegen(context, builder, signature, args):
        array_type = signature.args[0]
        view = context.make_array(array_type)(context, builder, args[0])
        pointer = cgutils.get_item_pointer(
            context, builder, array_type, view, [args[1]], wraparound=False
        )
        i32 = ir.IntType(32)
        byte_pointer = builder.bitcast(pointer, ir.IntType(8).as_pointer())  # one declaration
        fnty = ir.FunctionType(ir.VoidType(), [byte_pointer.type, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
        builder.call(fn, [byte_pointer, i32(_READ), i32(_KEEP_IN_ALL_CACHES), i32(_DATA)])
        return context.get_dummy_value()

    return types.void(array, index), codegen
