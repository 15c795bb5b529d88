"""A compiled pass as a numba first-class function value, made inside compiled code
without the dispatcher object's address.

numba's own cast of a dispatcher (a global of the generated module) to a
`types.FunctionType` stores the object's address in the machine code, and numba then
refuses to cache the function ("dynamic globals"). The intrinsic here builds the same
value — the pass's compiled entry point and its C wrapper, by symbol, its library
linked in (numba's `lower_cast_dispatcher_to_function_type`) — with no Python object
in it: the value is only ever called, never returned to Python.
"""

from __future__ import annotations

from numba.core import cgutils, types
from numba.extending import intrinsic


def function_value(dispatcher, signature):
    """An intrinsic of no arguments: `dispatcher` compiled for `signature` (a full numba
    signature, return type included, already compiled), as a first-class function."""
    function_type = types.FunctionType(signature)

    @intrinsic
    def value(typingctx):
        def codegen(context, builder, sig, args):
            cres = dispatcher.get_compile_result(signature)
            voidptr = context.get_value_type(types.voidptr)
            sfunc = cgutils.create_struct_proxy(function_type)(context, builder)
            sfunc.py_addr = voidptr(None)
            wrapper = cgutils.get_or_insert_function(
                builder.module, context.get_value_type(function_type.ftype).pointee,
                cres.fndesc.llvm_cfunc_wrapper_name)
            sfunc.c_addr = builder.bitcast(wrapper, voidptr)
            entry = context.declare_function(builder.module, cres.fndesc)
            sfunc.jit_addr = builder.bitcast(entry, voidptr)
            context.active_code_library.add_linking_library(cres.library)
            return sfunc._getvalue()
        return function_type(), codegen

    return value
