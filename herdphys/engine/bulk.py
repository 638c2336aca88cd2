"""Bulk reads from pymunk without per-call allocations: bodies and arbiters into numpy views.

``pymunk.batch.get_space_bodies`` and ``get_space_arbiters`` allocate a C struct on every call,
and turning their buffers into numpy arrays (``np.frombuffer`` then ``reshape``) costs as much
again, a cost a small herd's step notices (docs/speed.md). A :class:`BulkReader`
makes the struct once, calls the same native iterator pymunk's functions call, and keeps numpy
views of pymunk's buffer that it rebuilds only when pymunk grows the buffer (which changes its
capacity). It reads what ``pymunk.batch`` would, in the same layout
(``tests/test_contacts.py`` checks both agree).

This leans on pymunk 7.4's ``batch.Buffer`` internals (``_int_arr`` and ``_float_arr``, each a
``num``/``max``/``arr`` triple): pymunk is pinned to 7.4 in ``pyproject.toml`` for that reason
as for the layouts.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pymunk
import pymunk.batch as batch
from pymunk._chipmunk_cffi import ffi, lib


class BulkReader:
    """One kind of bulk read (bodies or arbiters, with given fields) from one space."""

    def __init__(self, space: pymunk.Space, fields: batch.BodyFields | batch.ArbiterFields
                 ) -> None:
        self.space = space
        bodies = isinstance(fields, batch.BodyFields)
        layout = (batch.get_body_layout(fields) if isinstance(fields, batch.BodyFields)
                  else batch.get_arbiter_layout(fields))
        self.int_stride = layout.int_stride
        self.float_stride = layout.float_stride
        self.layout = layout
        self.buffer = batch.Buffer()
        self._data = ffi.new("pmBatchedData *")
        self._data.fields = fields.value
        self._data.floatArray = self.buffer._float_arr
        self._data.intArray = self.buffer._int_arr
        if bodies:
            self._each = lib.cpSpaceEachBody
            self._iterator = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
        else:
            self._each = lib.cpSpaceEachCachedArbiter
            self._iterator = ffi.addressof(lib, "pmSpaceArbiterIteratorFuncBatched")
        self._capacity = (-1, -1)
        self._ints: np.ndarray = np.zeros((0, max(self.int_stride, 1)), dtype=np.int64)
        self._floats: np.ndarray = np.zeros((0, max(self.float_stride, 1)))

    def read(self) -> tuple[np.ndarray, np.ndarray]:
        """(ints (rows, int stride), floats (rows, float stride)): views valid until the next
        read."""
        int_arr: Any = self.buffer._int_arr
        float_arr: Any = self.buffer._float_arr
        int_arr.num = 0
        float_arr.num = 0
        self._each(self.space._space, self._iterator, self._data)
        capacity = (int_arr.max, float_arr.max)
        if capacity != self._capacity:
            self._rebuild(int_arr, float_arr)
        rows = (int_arr.num // self.int_stride if self.int_stride
                else float_arr.num // self.float_stride)
        return self._ints[:rows], self._floats[:rows]

    def _rebuild(self, int_arr: Any, float_arr: Any) -> None:
        self._capacity = (int_arr.max, float_arr.max)
        if self.int_stride and int_arr.max:
            raw = np.frombuffer(ffi.buffer(int_arr.arr, 8 * int_arr.max), dtype=np.int64)
            self._ints = raw[: raw.size - raw.size % self.int_stride].reshape(
                -1, self.int_stride)
        if self.float_stride and float_arr.max:
            raw = np.frombuffer(ffi.buffer(float_arr.arr, 8 * float_arr.max), dtype=np.float64)
            self._floats = raw[: raw.size - raw.size % self.float_stride].reshape(
                -1, self.float_stride)
