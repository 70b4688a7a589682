"""A NamedTuple of arrays passed to compiled code as one reference, its arrays borrowed: :func:`bundle`.

numba counts references to every array a compiled function holds, atomically. A NamedTuple is a
value: passing one to a compiled function, or to an inlined one (numba's inlining assigns the
arguments), takes and later drops a reference of each array in it, nested tuples included, and
numba's pruning of reference counts removes those pairs only within straight-line code. The
walk's controller tables hold 53 arrays, so a step of the compiled walk did about a thousand
atomic reference counts (counted per source line), and numba's increment and decrement were
about 40 % of the loop's samples under perf.

A bundle is a numba ``StructRef`` with the NamedTuple's fields (a tuple field becomes a bundle
too): one reference, so a call passes one count. Its writable C-contiguous arrays are borrowed:
views of the NamedTuple's data without numba's reference count (``numba.carray`` of the data
pointer), so that reading or passing them counts nothing either (numba's increment returns at
once on a view without one). The bundle's Python object keeps the NamedTuple alive; compiled
code must not keep a bundle, or an array it reads from one, past the call it was given in.
Compiled code reads a bundle's fields as it reads the tuple's (``b.name``), so the same compiled
functions take either. Python keeps the NamedTuple (readable, documented), and makes the bundle
where it calls the compiled code.
"""

from __future__ import annotations

from typing import Any

import numba as nb
from numba.core import types
from numba.experimental import structref
from numba.extending import intrinsic, overload

__all__ = ["Bundle", "BundleType", "bundle", "item"]


@structref.register
class BundleType(types.StructRef):
    """The numba type of a :class:`Bundle`: the fields' names and types."""

    def preprocess_fields(self, fields: Any) -> tuple[tuple[str, types.Type], ...]:
        """The fields' types without literal values (a bundle holds values, not constants)."""
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Bundle(structref.StructRefProxy):
    """A bundle as Python sees it: passed to compiled code, which reads its fields; it holds the
    NamedTuple whose arrays it borrows (``owner``)."""

    owner: Any


structref.define_boxing(BundleType, Bundle)


def _as_bundle(value: Any) -> Any:  # pragma: no cover - compiled code calls its overload
    """``value``, a tuple, as a bundle of the same fields (compiled code only)."""
    raise NotImplementedError


def _fields(value: Any) -> list[tuple[str, types.Type]]:
    """A tuple type's fields: a NamedTuple's, or a plain tuple's items as ``item0``, ``item1``, …"""
    named = isinstance(value, types.BaseNamedTuple)
    names = value.fields if named else [f"item{k}" for k in range(len(value))]
    return list(zip(names, value.types, strict=True))


def _borrowed(typ: Any) -> bool:
    """Whether a field of this type is borrowed: a writable C-contiguous array (a read-only one
    stays as it is, so that compiled code cannot write to it)."""
    return isinstance(typ, types.Array) and typ.layout == "C" and typ.mutable


def _field_type(typ: Any) -> Any:
    """A field's type in the bundle: a tuple's bundle, a borrowed array's view, or its own."""
    if isinstance(typ, types.BaseTuple):
        return _bundle_type(typ)
    return types.Array(typ.dtype, typ.ndim, "C") if _borrowed(typ) else typ


def _bundle_type(value: Any) -> BundleType:
    """The bundle type of a tuple type, its tuple fields bundled in turn."""
    return BundleType([(name, _field_type(typ)) for name, typ in _fields(value)])


@intrinsic
def _data_pointer(typingctx, array):
    """The data pointer of a C-contiguous array, typed by its dtype (for ``numba.carray``)."""

    def codegen(context, builder, signature, args):
        return context.make_array(signature.args[0])(context, builder, value=args[0]).data

    return types.CPointer(array.dtype)(array), codegen


@nb.njit(inline="always")
def _borrow(array):
    """A view of a C-contiguous array without numba's reference count (module docstring)."""
    return nb.carray(_data_pointer(array), array.shape)


@overload(_as_bundle)
def _as_bundle_overload(value):
    """The bundle of the tuple type ``value``: the constructor written out for its fields (numba
    types a StructRef's fields by name)."""
    if not isinstance(value, types.BaseTuple):
        return None
    named = isinstance(value, types.BaseNamedTuple)
    lines = ["def make(value):", "    b = new(kind)"]
    for k, (name, typ) in enumerate(_fields(value)):
        read = f"value.{name}" if named else f"value[{k}]"
        value_of = (f"as_bundle({read})" if isinstance(typ, types.BaseTuple)
                    else f"borrow({read})" if _borrowed(typ) else read)
        lines.append(f"    b.{name} = {value_of}")
    lines.append("    return b")
    scope: dict[str, Any] = {"new": structref.new, "kind": _bundle_type(value), "as_bundle": _as_bundle,
                             "borrow": _borrow}
    exec("\n".join(lines), scope)  # the constructor for these fields, written out
    return scope["make"]


def item(items: Any, c: int) -> Any:  # pragma: no cover - compiled code calls its overload
    """Entry ``c`` (a run-time index) of a tuple of arrays, or of its bundle (compiled code only)."""
    return items[c]


@overload(item, inline="always")
def _item_overload(items, c):
    """:func:`item` as a chain of constant-index branches: numba's run-time index into a tuple of
    arrays copies the whole tuple and takes a reference of each entry (~70 ns a read, measured); a
    constant index, or a bundle's field, reads the one entry (~2 ns)."""
    if isinstance(items, BundleType):
        reads = [f"items.{name}" for name, _ in items.field_dict.items()]
    elif isinstance(items, types.BaseTuple):
        reads = [f"items[{k}]" for k in range(len(items))]
    else:
        return None
    source = ["def item(items, c):"]
    for k, read in enumerate(reads[:-1]):
        source += [f"    if c == {k}:", f"        return {read}"]
    source.append(f"    return {reads[-1]}")
    scope: dict[str, Any] = {}
    exec("\n".join(source), scope)  # the branches for this tuple length, written out
    return scope["item"]


def _make(value):
    """The bundle of a NamedTuple (compiled per NamedTuple type: :data:`_MAKERS`)."""
    return _as_bundle(value)


#: :func:`_make` compiled: cached on disk for sagittal's own NamedTuples, per process for others.
#: numba's cache index of a function pickles every signature it has compiled, and loading it
#: unpickles them all: one NamedTuple another process cannot import (a test's, a script's) makes
#: the index fail to load in every process (ModuleNotFoundError, seen with the tests').
_MAKERS = {True: nb.njit(cache=True)(_make), False: nb.njit(_make)}


def bundle(value: tuple[Any, ...]) -> Bundle:
    """``value``, a NamedTuple of arrays, scalars and tuples (of arrays, or NamedTuples), as one
    reference for compiled code (module docstring); a tuple field is bundled too, its items as
    fields ``item0``, ``item1``, … (:func:`item` reads one at a run-time index). The bundle holds
    the same arrays (no copy; the writable C-contiguous ones borrowed): what compiled code writes
    into them, the NamedTuple's arrays show. It keeps ``value`` alive (``owner``).

    Parameters
    ----------
    value : NamedTuple

    Returns
    -------
    Bundle
    """
    made = _MAKERS[type(value).__module__.startswith("sagittal.")](value)
    made.owner = value  # the borrowed arrays' owner lives as long as the bundle
    return made
