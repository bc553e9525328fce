"""The exponents m, n of V(r) as compile-time constants of the numba kernels.

A kernel that takes m, n as plain floats must be compiled for every exponent pair it may
meet: the fast pair loops (powers by repeated squaring, unrolled for the exponents at hand)
then exist once per pair in every kernel, and a first run compiles all of them.  Passing
the exponents as `Exponent` values instead gives them a numba type that carries the value,
`ExponentType(12.0)`: each kernel is compiled (and cached) for the pairs actually used,
with m and n as constants that the compiler folds into the pair loop.

Inside a kernel an ExponentType value converts to float64 wherever a float is wanted, as a
constant.  Potential.tables() hands the kernels their exponents in this form.  An Exponent
is deliberately not a float subclass: numba's dispatcher would type every float subclass
alike (by its float-ness), whatever its value.
"""
from __future__ import annotations

from llvmlite import ir
from numba.core import types
from numba.core.datamodel import models
from numba.core.typeconv import Conversion
from numba.extending import NativeValue, lower_cast, register_model, typeof_impl, unbox


class Exponent:
    """A pair-potential exponent as the kernels take it: a number whose value is part of the
    kernel's type, so that each exponent pair gets kernels of its own.  float(e) is its value."""

    __slots__ = ("value", "_numba_type_")

    def __init__(self, value: float):
        self.value = float(value)
        # read by numba's dispatcher (in C) on every call: no Python-level typeof
        self._numba_type_ = ExponentType(self.value)

    def __float__(self) -> float:
        return self.value

    def __eq__(self, other) -> bool:
        return isinstance(other, Exponent) and other.value == self.value

    def __hash__(self) -> int:
        return hash(("Exponent", self.value))

    def __repr__(self) -> str:
        return f"Exponent({self.value!r})"

    def __reduce__(self):
        return Exponent, (self.value,)


class ExponentType(types.Literal):
    """numba type of an Exponent: the value is part of the type (as for numba's integer
    literals), and converts to a float64 constant."""

    def __init__(self, value: float):
        super().__init__(float(value))

    def can_convert_to(self, typingctx, other):
        conv = typingctx.can_convert(types.float64, other)
        if conv is not None:
            return max(conv, Conversion.promote)


@typeof_impl.register(Exponent)
def _typeof_exponent(value, context):
    return value._numba_type_


@register_model(ExponentType)
class _ExponentModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, ir.DoubleType())


@unbox(ExponentType)
def _unbox_exponent(typ, obj, c):
    # the value is in the type: nothing to read from the Python object
    return NativeValue(c.context.get_constant(types.float64, typ.literal_value))


@lower_cast(ExponentType, types.Number)
def _exponent_to_number(context, builder, fromty, toty, val):
    constant = context.get_constant(types.float64, fromty.literal_value)
    return context.cast(builder, constant, types.float64, toty)
