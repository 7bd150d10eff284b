# Copyright 2026 truckseat_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
CDR templates: serialize fixed-layout messages by patching numbers into a byte template.

The simulator publishes the same messages every period with only their numbers changed
(names, frame ids, covariances and array lengths are fixed). :class:`CdrTemplate` serializes
such a message once with rclpy and finds the byte offset of every changing field (by setting
a unique sentinel value and locating it), so that later serializations are a copy of the
template and a few ``struct.pack_into`` calls: a few microseconds instead of rclpy's
Python-to-C conversion of every field. Tests check that rclpy deserializes the result to
exactly the message an attribute-by-attribute fill gives.

The template is canonical CDR (:func:`~truckseat_ros.bag.cdr.trim_cdr`): rclpy can leave
bytes of process memory in alignment padding, which would make two identical runs write
different bytes and put process memory into recordings.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import copy
import operator
import re
import struct

import numpy as np
from rclpy.serialization import serialize_message

from ..bag.cdr import trim_cdr

_PATH = re.compile(r'^([A-Za-z_][\w.]*?)(?:\[(\d+)\])?$')
_FORMATS = {'d': '<d', 'i': '<i', 'I': '<I'}


def type_name(msg_type: type) -> str:
    """Return ``pkg/msg/Type`` of an rclpy message class."""
    return f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"


def set_field(msg, path: str, value) -> None:
    """Set ``value`` at ``path`` (``header.stamp.sec``, ``position[2]``) of ``msg``."""
    m = _PATH.match(path)
    if not m:
        raise ValueError(f'bad field path {path!r}')
    *parents, attr = m.group(1).split('.')
    for p in parents:
        msg = getattr(msg, p)
    if m.group(2) is None:
        setattr(msg, attr, value)
    else:
        getattr(msg, attr)[int(m.group(2))] = value


class CdrTemplate:
    """
    Serialize one fixed-layout message type fast.

    Parameters
    ----------
    msg : rclpy message
        A fully built message: every string, name and array already has its final value
        or length; only the fields listed in ``fields`` will change.
    fields : sequence of (path, kind)
        The changing fields, ``kind`` ``'d'`` (float64), ``'i'`` (int32) or ``'I'``
        (uint32), e.g. ``('header.stamp.sec', 'i')``, ``('position[0]', 'd')``.

    Examples
    --------
    >>> from geometry_msgs.msg import WrenchStamped
    >>> t = CdrTemplate(WrenchStamped(), [('header.stamp.sec', 'i'), ('wrench.force.z', 'd')])
    >>> len(t.pack((3, 150.0))) == len(serialize_message(WrenchStamped()))
    True

    """

    def __init__(self, msg, fields: Sequence[tuple[str, str]]):
        kinds = [k for _, k in fields]
        base = serialize_message(msg)
        offsets = []
        for i, (path, kind) in enumerate(fields):
            probe = copy.deepcopy(msg)
            sentinel = self._sentinel(kind, i)
            set_field(probe, path, sentinel)
            raw = serialize_message(probe)
            if len(raw) != len(base):
                raise ValueError(f'{path}: setting it changes the message length')
            pattern = struct.pack(_FORMATS[kind], sentinel)
            at = raw.find(pattern)
            if at < 0 or raw.find(pattern, at + 1) >= 0:
                raise ValueError(f'{path}: could not locate the field in the CDR bytes')
            offsets.append(at)
        self._template = trim_cdr(bytes(base), type_name(type(msg)))
        #: byte offset and kind of every changing field (order of ``fields``)
        self.offsets, self.kinds = tuple(offsets), tuple(kinds)
        if any(off + struct.calcsize(_FORMATS[k]) > len(self._template)
               for off, k in zip(offsets, kinds)):
            raise ValueError('a changing field lies outside the canonical CDR bytes')
        # one pack_into per run of fields adjacent in the bytes (in any order in ``fields``)
        # and of the same kind; a run's values are taken out of ``values`` by one itemgetter
        order = sorted(range(len(fields)), key=offsets.__getitem__)
        self._runs = []
        i = 0
        while i < len(order):
            j = i + 1
            kind = kinds[order[i]]
            size = struct.calcsize(_FORMATS[kind])
            while (j < len(order) and kinds[order[j]] == kind
                   and offsets[order[j]] == offsets[order[j - 1]] + size):
                j += 1
            idx = order[i:j]
            get = operator.itemgetter(*idx) if len(idx) > 1 else None
            self._runs.append((struct.Struct('<' + kind * (j - i)), offsets[idx[0]], get,
                               idx[0]))
            i = j

    @staticmethod
    def _sentinel(kind: str, i: int):
        if kind == 'd':
            return 7.0e-300 * (1.0 + 0.001 * i) + 1.2345678901234567e17 * (i + 1)
        return 0x2B3C4D5E - 7919 * i if kind == 'i' else 0x1A2B3C4D + 7919 * i

    def pack(self, values: Sequence) -> bytes:
        """Return the CDR bytes with ``values`` (in the order of ``fields``) patched in."""
        buf = bytearray(self._template)
        for fmt, off, get, i in self._runs:
            if get is None:
                fmt.pack_into(buf, off, values[i])
            else:
                fmt.pack_into(buf, off, *get(values))
        return bytes(buf)


class CdrFrame:
    """
    Serialize several fixed-layout messages at once: their templates side by side in one buffer.

    Each :class:`CdrTemplate` is placed at a multiple of 8 bytes of one reused buffer, so that
    the changing fields of every message are elements of a few numpy views of it (one per
    kind and byte alignment: the float64 fields of canonical CDR share one). :meth:`pack`
    writes all numbers with one fancy assignment per view and cuts the buffer into the
    messages' bytes: what the templates' own :meth:`CdrTemplate.pack` gives, bit for bit.

    Parameters
    ----------
    templates : mapping
        Key -> :class:`CdrTemplate`; :meth:`pack` returns the same keys, in this order.

    Examples
    --------
    >>> from geometry_msgs.msg import WrenchStamped
    >>> t = CdrTemplate(WrenchStamped(), [('header.stamp.sec', 'i'), ('wrench.force.z', 'd')])
    >>> f = CdrFrame({'a': t, 'b': t})
    >>> out = f.pack(np.array([1.5, -2.0]), np.array([3, 4]))
    >>> out['b'] == t.pack((4, -2.0))
    True

    """

    _DTYPES = {'d': '<f8', 'i': '<i4', 'I': '<u4'}

    def __init__(self, templates: Mapping[str, CdrTemplate]):
        spans, places = [], {'d': [], 'i': [], 'I': []}
        size = 0
        for key, t in templates.items():
            start = size
            for off, kind in zip(t.offsets, t.kinds):
                places[kind].append(start + off)
            size = start + len(t._template)
            spans.append((key, start, size))
            size += -size % 8
        self._buf = bytearray(size)
        for key, start, end in spans:
            self._buf[start:end] = templates[key]._template
        self._mv = memoryview(self._buf)
        self._spans = tuple(spans)
        self.sizes = {'d': len(places['d']), 'i': len(places['i']) + len(places['I'])}
        # ints: the 'i' and 'I' fields in field order, as pack's ``ints`` gives them
        int_order = []
        for t in templates.values():
            int_order += [k for k in t.kinds if k != 'd']
        self._groups = []
        for kind, width in (('d', 8), ('i', 4), ('I', 4)):
            at = np.array(places[kind], dtype=np.intp)
            which = np.arange(at.size) if kind == 'd' else np.flatnonzero(
                np.array([k == kind for k in int_order], dtype=bool))
            for r in sorted(set((at % width).tolist())):
                sel = at % width == r
                view = np.ndarray(((size - r) // width,), dtype=self._DTYPES[kind],
                                  buffer=self._buf, offset=r)
                self._groups.append((kind, view, (at[sel] - r) // width, which[sel]))

    def pack(self, doubles: np.ndarray, ints: np.ndarray) -> dict[str, bytes]:
        """
        Return every message's CDR bytes with the numbers patched in.

        ``doubles``: the float64 fields of every template in order (template by template, each
        in the order of its ``fields``); ``ints``: the int32 and uint32 fields likewise.
        """
        for kind, view, pos, which in self._groups:
            view[pos] = (doubles if kind == 'd' else ints)[which]
        mv = self._mv
        return {key: bytes(mv[a:b]) for key, a, b in self._spans}
