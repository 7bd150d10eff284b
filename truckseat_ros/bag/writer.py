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
A crash-tolerant rosbag2 (MCAP storage) writer in pure Python: never imports rclpy.

The bag is a directory ``<bag>/`` holding ``metadata.yaml`` (rosbag2 version 9) and
``<bag>/<bag>_0.mcap`` (profile ``ros2``, ``ros2msg`` schemas, ``cdr`` channels carrying
``offered_qos_profiles`` and ``topic_type_hash`` metadata, a ``rosbag2`` metadata record with
``serialized_metadata``, chunk compression zstd/lz4/none, message indexes and a summary).

Crash safety: schemas, channels and metadata records go to disk as soon as they are added,
the pending chunk is closed and handed to the OS at least every ``flush_period_s`` seconds of
wall time, and ``metadata.yaml`` exists from the moment the writer opens. A writer killed with
SIGKILL therefore loses at most the last flush period; :func:`truckseat_ros.bag.recover`
turns the truncated file into a complete indexed one.

Examples
--------
>>> from truckseat_ros.bag import BagWriter
>>> with BagWriter('/tmp/run1', overwrite='rename') as bag:      # doctest: +SKIP
...     imu = bag.add_topic('/imu', 'sensor_msgs/msg/Imu')
...     bag.write(imu, cdr_bytes, log_time_ns=sim_time_ns)

"""

from __future__ import annotations

from array import array
from collections import deque
from collections.abc import Mapping, Sequence
import contextlib
import logging
import os
from pathlib import Path
import struct
import sys
import threading
import time
from typing import Any
import zlib

import yaml

from . import schemas as _schemas

#: Seconds between rewrites of metadata.yaml while recording (it is always rewritten on
#: close; ``truckseat-bag recover`` regenerates it after a crash). A YAML dump costs about
#: 15 ms of Python, which a real-time simulation thread sharing the GIL should not pay often.
METADATA_PERIOD_S = 10.0
#: Marker of a batch of messages in the background queue (see :meth:`BagWriter.write_batch`).
_BATCH = -2
_LOG = logging.getLogger(__name__)

MAGIC = b'\x89MCAP0\r\n'

# MCAP record opcodes (https://mcap.dev/spec).
OP_HEADER = 0x01
OP_FOOTER = 0x02
OP_SCHEMA = 0x03
OP_CHANNEL = 0x04
OP_MESSAGE = 0x05
OP_CHUNK = 0x06
OP_MESSAGE_INDEX = 0x07
OP_CHUNK_INDEX = 0x08
OP_ATTACHMENT = 0x09
OP_ATTACHMENT_INDEX = 0x0A
OP_STATISTICS = 0x0B
OP_METADATA = 0x0C
OP_METADATA_INDEX = 0x0D
OP_SUMMARY_OFFSET = 0x0E
OP_DATA_END = 0x0F

#: Compression names accepted by :class:`BagWriter`, mapped to the MCAP chunk spelling.
COMPRESSIONS = {'zstd': 'zstd', 'lz4': 'lz4', 'none': '', '': ''}

_MSG_HDR = struct.Struct('<BQHIQQ')  # opcode, length, channel, sequence, log, publish
_LITTLE = sys.byteorder == 'little'


def package_version() -> str:
    """
    Return the installed truckseat_ros version.

    Returns
    -------
    str
        E.g. ``'0.1.0'``; ``'unknown'`` when the package is not installed.

    """
    try:
        from importlib.metadata import version

        return version('truckseat_ros')
    except Exception:  # noqa: BLE001 - not installed (source checkout)
        return 'unknown'


def library_string() -> str:
    """
    Return the MCAP header ``library`` string.

    Returns
    -------
    str
        ``'truckseat_ros/<version> truckseat_ros.bag.BagWriter'``.

    """
    return f'truckseat_ros/{package_version()} truckseat_ros.bag.BagWriter'


# --------------------------------------------------------------------------- record encoding
def _enc_str(s: str) -> bytes:
    """Encode an MCAP string (uint32 length + UTF-8)."""
    b = s.encode('utf-8')
    return struct.pack('<I', len(b)) + b


def _enc_map(d: Mapping[str, str]) -> bytes:
    """Encode an MCAP ``Map<string, string>`` (uint32 byte length + key/value pairs)."""
    body = b''.join(_enc_str(str(k)) + _enc_str(str(v)) for k, v in d.items())
    return struct.pack('<I', len(body)) + body


def _record(op: int, body: bytes) -> bytes:
    """Frame a record: opcode (uint8), content length (uint64), content."""
    return struct.pack('<BQ', op, len(body)) + body


def _schema_record(schema_id: int, name: str, encoding: str, data: bytes) -> bytes:
    """Encode a Schema record."""
    return _record(OP_SCHEMA, struct.pack('<H', schema_id) + _enc_str(name)
                   + _enc_str(encoding) + struct.pack('<I', len(data)) + data)


def _channel_record(channel_id: int, schema_id: int, topic: str, encoding: str,
                    metadata: Mapping[str, str]) -> bytes:
    """Encode a Channel record."""
    return _record(OP_CHANNEL, struct.pack('<HH', channel_id, schema_id) + _enc_str(topic)
                   + _enc_str(encoding) + _enc_map(metadata))


def _metadata_record(name: str, metadata: Mapping[str, str]) -> bytes:
    """Encode a Metadata record."""
    return _record(OP_METADATA, _enc_str(name) + _enc_map(metadata))


def compressor(name: str, level: int | None = None):
    """
    Return ``(mcap_name, function(bytes) -> bytes)`` for a chunk compression name.

    Parameters
    ----------
    name : str
        ``'zstd'``, ``'lz4'`` or ``'none'``.
    level : int, optional
        Compression level (zstd default 3, lz4 default 0).

    Raises
    ------
    ValueError
        For an unknown name.

    """
    key = (name or 'none').lower()
    if key not in COMPRESSIONS:
        raise ValueError(f'compression {name!r} is not one of zstd, lz4, none')
    if key == 'zstd':
        import zstandard

        cctx = zstandard.ZstdCompressor(level=3 if level is None else int(level))
        return 'zstd', cctx.compress
    if key == 'lz4':
        import lz4.frame

        lvl = 0 if level is None else int(level)
        return 'lz4', lambda b: lz4.frame.compress(b, compression_level=lvl)
    return '', bytes


class BagWriteError(RuntimeError):
    """The writer failed (disk full, closed, background thread died); the message says why."""


class _McapCore:
    """The MCAP file state: records, the pending chunk, indexes, statistics. Not thread-safe."""

    def __init__(self, path: Path, compression: str, level: int | None) -> None:
        self.compression, self._compress = compressor(compression, level)
        self.path = path
        self._fh = open(path, 'xb')  # noqa: SIM115 - lives as long as the writer
        self.pos = 0
        self._crc = 0
        self.schemas: dict[int, bytes] = {}
        self.channels: dict[int, bytes] = {}
        self.chunk_indexes: list[bytes] = []
        self.metadata_indexes: list[bytes] = []
        self.counts: dict[int, int] = {}
        self.seq: dict[int, int] = {}
        self.message_count = 0
        self.start = None
        self.end = None
        self.chunks_written = 0
        self._new_chunk()
        self._write(MAGIC)
        self._write(_record(OP_HEADER, _enc_str('ros2') + _enc_str(library_string())))
        self.sync()

    # ---- file
    def _write(self, data: bytes) -> None:
        self._fh.write(data)
        self._crc = zlib.crc32(data, self._crc)
        self.pos += len(data)

    def sync(self, fsync: bool = False) -> None:
        self._fh.flush()
        if fsync:
            os.fsync(self._fh.fileno())

    # ---- data-section records
    def add_schema(self, schema_id: int, name: str, data: bytes) -> None:
        rec = _schema_record(schema_id, name, 'ros2msg', data)
        self.schemas[schema_id] = rec
        self._write(rec)

    def add_channel(self, channel_id: int, schema_id: int, topic: str,
                    metadata: Mapping[str, str]) -> None:
        rec = _channel_record(channel_id, schema_id, topic, 'cdr', metadata)
        self.channels[channel_id] = rec
        self.counts[channel_id] = 0
        self.seq[channel_id] = 0
        self._write(rec)

    def add_metadata(self, name: str, metadata: Mapping[str, str]) -> None:
        rec = _metadata_record(name, metadata)
        self.metadata_indexes.append(_record(
            OP_METADATA_INDEX, struct.pack('<QQ', self.pos, len(rec)) + _enc_str(name)))
        self._write(rec)

    # ---- chunks
    def _new_chunk(self) -> None:
        self.buf = bytearray()
        self.idx: dict[int, array] = {}
        self.unsorted: set[int] = set()  # channels whose index needs sorting by log time
        self.c_start = None
        self.c_end = None
        self.c_t0 = 0.0

    def append(self, cid: int, log_time: int, pub_time: int, data: bytes) -> None:
        buf = self.buf
        if not buf:
            self.c_t0 = time.monotonic()
            self.c_start = self.c_end = log_time
        elif log_time < self.c_start:
            self.c_start = log_time
        elif log_time > self.c_end:
            self.c_end = log_time
        ix = self.idx.get(cid)
        if ix is None:
            ix = self.idx[cid] = array('Q')
        elif ix[-2] > log_time:
            self.unsorted.add(cid)
        ix.append(log_time)
        ix.append(len(buf))
        seq = self.seq[cid]
        self.seq[cid] = (seq + 1) & 0xFFFFFFFF
        buf += _MSG_HDR.pack(OP_MESSAGE, 22 + len(data), cid, seq, log_time, pub_time)
        buf += data
        self.counts[cid] += 1

    def close_chunk(self) -> bool:
        """Compress and write the pending chunk and its message indexes; False if empty."""
        if not self.buf:
            return False
        raw = bytes(self.buf)
        comp = self._compress(raw)
        head = struct.pack('<QQQI', self.c_start, self.c_end, len(raw), zlib.crc32(raw))
        body_len = len(head) + 4 + len(self.compression) + 8 + len(comp)
        chunk_start = self.pos
        self._write(struct.pack('<BQ', OP_CHUNK, body_len) + head + _enc_str(self.compression)
                    + struct.pack('<Q', len(comp)))
        self._write(comp)
        chunk_len = self.pos - chunk_start
        offsets = []
        n = 0
        for cid in sorted(self.idx):
            ix = self.idx[cid]
            if cid in self.unsorted:  # message indexes are sorted by log time
                pairs = sorted(zip(ix[0::2], ix[1::2], strict=True))
                ix = array('Q', [v for pair in pairs for v in pair])
            if not _LITTLE:
                ix = array('Q', ix)
                ix.byteswap()
            entries = ix.tobytes()
            n += len(ix) // 2
            offsets.append(struct.pack('<HQ', cid, self.pos))
            self._write(_record(OP_MESSAGE_INDEX,
                                struct.pack('<HI', cid, len(entries)) + entries))
        index_len = self.pos - chunk_start - chunk_len
        off_map = b''.join(offsets)
        self.chunk_indexes.append(_record(
            OP_CHUNK_INDEX,
            struct.pack('<QQQQ', self.c_start, self.c_end, chunk_start, chunk_len)
            + struct.pack('<I', len(off_map)) + off_map + struct.pack('<Q', index_len)
            + _enc_str(self.compression) + struct.pack('<QQ', len(comp), len(raw))))
        self.message_count += n
        self.start = self.c_start if self.start is None else min(self.start, self.c_start)
        self.end = self.c_end if self.end is None else max(self.end, self.c_end)
        self.chunks_written += 1
        self._new_chunk()
        return True

    def pending(self) -> int:
        """Return the number of messages in the pending chunk."""
        return sum(len(ix) for ix in self.idx.values()) // 2

    # ---- end of file
    def finish(self, rosbag2_metadata: str) -> None:
        self.close_chunk()
        self.add_metadata('rosbag2', {'serialized_metadata': rosbag2_metadata})
        self._write(_record(OP_DATA_END, struct.pack('<I', self._crc)))
        summary_start = self.pos
        crc = 0
        groups = []

        def put(op: int, recs: list[bytes]) -> None:
            nonlocal crc
            if not recs:
                return
            start = self.pos
            data = b''.join(recs)
            crc = zlib.crc32(data, crc)
            self._fh.write(data)
            self.pos += len(data)
            groups.append((op, start, self.pos - start))

        put(OP_SCHEMA, [self.schemas[k] for k in sorted(self.schemas)])
        put(OP_CHANNEL, [self.channels[k] for k in sorted(self.channels)])
        counts = b''.join(struct.pack('<HQ', k, v) for k, v in sorted(self.counts.items()))
        put(OP_STATISTICS, [_record(OP_STATISTICS, struct.pack(
            '<QHIIIIQQ', self.message_count, len(self.schemas), len(self.channels), 0,
            len(self.metadata_indexes), self.chunks_written, self.start or 0, self.end or 0)
            + struct.pack('<I', len(counts)) + counts)])
        put(OP_CHUNK_INDEX, self.chunk_indexes)
        put(OP_METADATA_INDEX, self.metadata_indexes)
        offsets_start = self.pos
        offs = b''.join(_record(OP_SUMMARY_OFFSET, struct.pack('<BQQ', op, start, length))
                        for op, start, length in groups)
        crc = zlib.crc32(offs, crc)
        footer_head = struct.pack('<BQQQ', OP_FOOTER, 20, summary_start, offsets_start)
        crc = zlib.crc32(footer_head, crc)
        self._fh.write(offs + footer_head + struct.pack('<I', crc) + MAGIC)
        self.pos += len(offs) + len(footer_head) + 4 + len(MAGIC)
        self.sync(fsync=True)
        self._fh.close()

    def abort(self) -> None:
        try:
            self._fh.close()
        except OSError:
            pass


def _claim_directory(path: Path, overwrite: str) -> Path:
    """Create the bag directory; never reuse an existing path."""
    if overwrite not in ('refuse', 'rename'):
        raise ValueError(f"overwrite must be 'refuse' or 'rename', not {overwrite!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        path.mkdir()
        return path
    except FileExistsError:
        if overwrite == 'refuse':
            raise FileExistsError(
                17, f'bag path {str(path)!r} exists already; refusing to overwrite it (choose '
                'another output path or pass overwrite="rename")', str(path)) from None
    for i in range(1, 100000):
        candidate = path.with_name(f'{path.name}_{i}')
        try:
            candidate.mkdir()
        except FileExistsError:
            continue
        _LOG.warning('bag path %s exists; writing to %s instead', path, candidate)
        return candidate
    raise FileExistsError(17, f'no free name found next to {str(path)!r}', str(path))


class BagWriter:
    """
    Write a rosbag2 bag (directory + ``metadata.yaml`` v9 + one MCAP file).

    Parameters
    ----------
    path : str or os.PathLike
        The bag directory to create. Its MCAP file is ``<path>/<name>_0.mcap``.
    compression : {'zstd', 'lz4', 'none'}
        MCAP chunk compression (default ``'zstd'``).
    chunk_size : int
        Close a chunk once its uncompressed size reaches this many bytes (default 1 MiB).
    flush_period_s : float or None
        Close the pending chunk and hand it to the OS at least this often, in seconds of wall
        time (default 1.0). ``None`` or 0 disables the time-based flush (size only).
    background : bool
        If true, :meth:`write` only appends to a bounded queue and a writer thread does the
        compression and file writes (for a real-time tick thread).
    overwrite : {'refuse', 'rename'}
        An existing ``path`` is never overwritten: ``'refuse'`` raises
        :class:`FileExistsError` naming it; ``'rename'`` picks ``<path>_1``, ``<path>_2``, …
        (see :attr:`path` and :attr:`renamed`).
    compression_level : int, optional
        zstd level (default 3) or lz4 level (default 0).
    queue_size : int
        Bound of the background queue, in messages (default 100000). A full queue drops the
        message and counts it in :attr:`stats` ``['dropped']``.
    custom_data : dict of str to str, optional
        Extra ``custom_data`` entries for ``metadata.yaml``.
    ros_distro : str, optional
        Stored as ``ros_distro`` (default: ``$ROS_DISTRO`` or ``''``).

    Attributes
    ----------
    path : pathlib.Path
        The bag directory actually used.
    mcap_path : pathlib.Path
        The MCAP file inside it.
    renamed : bool
        True if ``overwrite='rename'`` picked another name than asked for.

    Notes
    -----
    Times are integer nanoseconds supplied by the caller (the simulator passes sim time; the
    recorder passes receive time). :meth:`close` is idempotent and may be called from a
    signal-triggered shutdown path: if it interrupts a :meth:`write` of the same thread, the
    close completes when that write returns.

    """

    def __init__(self, path: str | os.PathLike, compression: str = 'zstd',
                 chunk_size: int = 1 << 20, flush_period_s: float | None = 1.0,
                 background: bool = False, overwrite: str = 'refuse',
                 compression_level: int | None = None, queue_size: int = 100_000,
                 custom_data: Mapping[str, str] | None = None,
                 ros_distro: str | None = None) -> None:
        compressor(compression)  # validate before creating anything
        if chunk_size <= 0:
            raise ValueError(f'chunk_size must be positive, got {chunk_size}')
        if flush_period_s is not None and flush_period_s < 0:
            raise ValueError(f'flush_period_s must be >= 0, got {flush_period_s}')
        asked = Path(os.fspath(path)).expanduser().absolute()
        self.path = _claim_directory(asked, overwrite)
        self.renamed = self.path != asked
        self.mcap_path = self.path / f'{self.path.name}_0.mcap'
        self.compression = (compression or 'none').lower()
        self.chunk_size = int(chunk_size)
        self.flush_period_s = float(flush_period_s) if flush_period_s else 0.0
        self.background = bool(background)
        self._custom = {'truckseat_ros_version': package_version()}
        self._custom.update({str(k): str(v) for k, v in (custom_data or {}).items()})
        self._distro = os.environ.get('ROS_DISTRO', '') if ros_distro is None else ros_distro
        self._lock = threading.RLock()
        self._tls = threading.local()  # .in_write: this thread is inside write()
        self._close_requested = False
        self._closed = False
        self._error: BaseException | None = None
        self._topics: dict[str, int] = {}
        self._topic_info: dict[int, dict[str, Any]] = {}
        self._schema_ids: dict[str, int] = {}
        self._dropped = 0
        self._queue: deque = deque()
        self._queue_size = int(queue_size)
        self._meta_written_count = -1
        self._meta_due = 0.0  # monotonic time of the next allowed metadata.yaml rewrite
        self._core = _McapCore(self.mcap_path, self.compression, compression_level)
        self._write_metadata_yaml()
        self._stop = threading.Event()
        # set by write_batch() (a producer's whole period) so that the writer thread works
        # right after the producer, not at a random phase of its own polling
        self._has_batch = threading.Event()
        self._thread: threading.Thread | None = None
        if self.background:
            self._thread = threading.Thread(target=self._bg_loop, name='truckseat-bag-writer',
                                            daemon=True)
            self._thread.start()
        elif self.flush_period_s:
            self._thread = threading.Thread(target=self._flush_loop,
                                            name='truckseat-bag-flusher', daemon=True)
            self._thread.start()
        if self.renamed:
            _LOG.warning('recording to %s', self.path)

    # ------------------------------------------------------------------ topics and metadata
    def add_topic(self, name: str, msg_type: str, qos_profiles: Any = None, *,
                  definition: str | None = None, type_hash: str | None = None) -> int:
        """
        Register a topic (MCAP schema + channel) and return its channel id.

        Parameters
        ----------
        name : str
            Topic name, e.g. ``/imu``.
        msg_type : str
            ``pkg/msg/Type`` (``pkg/Type`` accepted).
        qos_profiles : None, dict, QoSProfile-like or list of them
            Offered QoS profiles stored as ``offered_qos_profiles``; ``None`` stores one
            default profile (reliable, volatile, keep_last 10).
        definition : str, optional
            Full ``ros2msg`` definition; looked up from the share directories by default.
        type_hash : str, optional
            ``RIHS01_…`` hash; read from the interface's ``.json`` file by default.

        Returns
        -------
        int
            The channel id (pass it or the name to :meth:`write`).

        Raises
        ------
        truckseat_ros.bag.schemas.InterfaceNotFoundError
            If the definition or hash is needed and not found (names type and searched paths).
        ValueError
            If the topic exists with another type.

        """
        self._check_open()
        msg_type = _schemas.normalize_type(msg_type)
        with self._lock:
            if name in self._topics:
                cid = self._topics[name]
                if self._topic_info[cid]['type'] != msg_type:
                    raise ValueError(f'topic {name!r} already added with type '
                                     f'{self._topic_info[cid]["type"]}, not {msg_type}')
                return cid
        text = _schemas.full_definition(msg_type) if definition is None else definition
        if type_hash is None:
            try:
                type_hash = _schemas.type_hash(msg_type)
            except _schemas.InterfaceNotFoundError:
                if definition is None:
                    raise
                type_hash = ''
        profiles = _schemas.qos_profiles_list(qos_profiles)
        qos_yaml = _schemas.qos_profiles_yaml(profiles)
        with self._guard():
            self._check_open()
            sid = self._schema_ids.get(msg_type)
            if sid is None:
                sid = self._schema_ids[msg_type] = len(self._schema_ids) + 1
                self._core.add_schema(sid, msg_type, text.encode('utf-8'))
            cid = len(self._topics) + 1
            self._core.add_channel(cid, sid, name, {'offered_qos_profiles': qos_yaml,
                                                    'topic_type_hash': type_hash})
            self._core.sync()
            self._topics[name] = cid
            self._topic_info[cid] = {'name': name, 'type': msg_type, 'qos': profiles,
                                     'hash': type_hash}
            self._write_metadata_yaml()
        self._deferred_close()
        return cid

    @contextlib.contextmanager
    def _guard(self):
        """Hold the lock, flagged so that a signal-handler close() in this thread defers."""
        tls = self._tls
        tls.in_write = True
        try:
            with self._lock:
                yield
        finally:
            tls.in_write = False

    def _deferred_close(self) -> None:
        if self._close_requested:
            self.close()

    def add_metadata(self, name: str, data: Mapping[str, Any]) -> None:
        """
        Store an MCAP metadata record (e.g. the run's parameter set, the package version).

        Parameters
        ----------
        name : str
            Record name, e.g. ``truckseat_params``. ``rosbag2`` is reserved.
        data : mapping
            Keys are stored as strings; string values as they are, other values as JSON
            (``0.5``, ``true``, ``[1, 2]``). The input is not modified.

        """
        import json

        if name == 'rosbag2':
            raise ValueError("metadata name 'rosbag2' is reserved for the rosbag2 record")
        self._check_open()
        flat = {str(k): (v if isinstance(v, str) else json.dumps(v, default=str))
                for k, v in dict(data).items()}
        with self._guard():
            self._check_open()
            self._core.add_metadata(name, flat)
            self._core.sync()
        self._deferred_close()

    @property
    def topics(self) -> dict[str, int]:
        """Map each registered topic name to its channel id (a copy)."""
        return dict(self._topics)

    # ------------------------------------------------------------------ writing
    def write(self, topic: str | int, data: bytes, log_time_ns: int,
              publish_time_ns: int | None = None) -> bool:
        """
        Write one CDR-serialised message.

        Parameters
        ----------
        topic : str or int
            Topic name or the channel id returned by :meth:`add_topic`.
        data : bytes
            The serialised message (e.g. ``rclpy.serialization.serialize_message``); copied
            if it is a mutable buffer.
        log_time_ns : int
            Log (receive / sim) time in nanoseconds; playback schedules on it.
        publish_time_ns : int, optional
            Publish time in nanoseconds (default: ``log_time_ns``).

        Returns
        -------
        bool
            True if written (or queued); False if the background queue was full and the
            message was dropped (counted in :attr:`stats`).

        Raises
        ------
        KeyError
            For an unknown topic.
        BagWriteError
            If the writer is closed or its background thread failed.

        """
        cid = topic if isinstance(topic, int) else self._topics.get(topic)
        if cid is None or cid not in self._topic_info:
            raise KeyError(f'unknown topic {topic!r}; call add_topic() first')
        if self._closed or self._error is not None:
            self._check_open()
        if not isinstance(data, bytes):
            data = bytes(data)
        log_time_ns = int(log_time_ns)
        pub = log_time_ns if publish_time_ns is None else int(publish_time_ns)
        if self.background:
            if len(self._queue) >= self._queue_size:
                self._dropped += 1
                return False
            item = (cid, log_time_ns, pub, data)
            self._queue.append(item)
            if self._closed:
                self._unqueue_after_close(item)
            return True
        tls = self._tls
        tls.in_write = True  # before taking the lock: a signal-handler close() defers
        try:
            with self._lock:
                # a signal-handler close() may have run between the check above and the flag
                # (it finished the file): never report a message as written that is not
                self._check_open()
                core = self._core
                core.append(cid, log_time_ns, pub, data)
                if len(core.buf) >= self.chunk_size or (
                        self.flush_period_s
                        and time.monotonic() - core.c_t0 >= self.flush_period_s):
                    self._flush_locked()
        finally:
            tls.in_write = False
        if self._close_requested:
            self.close()
        return True

    def _unqueue_after_close(self, item) -> None:
        """
        Take back an item queued while close() ran (a signal handler) and raise.

        If the writer thread drained it before finishing the file, it is written and this
        returns; otherwise it is removed from the queue and BagWriteError is raised.
        """
        for i, queued in enumerate(self._queue):
            if queued is item:
                del self._queue[i]
                self._check_open()

    def _flush_locked(self, force: bool = False) -> None:
        self._core.close_chunk()
        self._core.sync()
        now = time.monotonic()
        if self._core.message_count != self._meta_written_count and (
                force or now >= self._meta_due):
            # at most every METADATA_PERIOD_S (or flush period): size-triggered flushes of a
            # fast writer must not pay for a YAML dump each
            self._meta_due = now + max(METADATA_PERIOD_S, self.flush_period_s)
            self._write_metadata_yaml()

    def write_batch(self, items: Sequence[tuple[int, int, bytes]], notify: bool = True) -> bool:
        """
        Write several messages with one call: ``(channel id, log time [ns], bytes)`` each.

        The publish time of each message is its log time. In background mode the batch is
        one queue entry, so a real-time producer pays one call for a whole publish period,
        and ``notify`` wakes the writer thread at once (so it works right after the producer,
        not at a random phase of its 10 ms polling; a producer running flat out passes False
        and lets batches accumulate); otherwise the messages are written one by one.
        Returns False if the background queue was full and the batch was dropped (each
        message counted in :attr:`stats`).
        """
        if self._closed or self._error is not None:
            self._check_open()
        if not self.background:
            for cid, log_ns, data in items:
                self.write(cid, data, log_ns)
            return True
        if len(self._queue) >= self._queue_size:
            self._dropped += len(items)
            return False
        for cid, _, data in items:
            if cid not in self._topic_info or not isinstance(data, bytes):
                raise KeyError(f'write_batch: unknown channel id {cid!r} or non-bytes data')
        item = (_BATCH, list(items))
        self._queue.append(item)
        if self._closed:
            self._unqueue_after_close(item)
        if notify:
            self._has_batch.set()
        return True

    def flush(self, timeout_s: float = 10.0) -> None:
        """
        Close the pending chunk, hand everything to the OS and rewrite ``metadata.yaml``.

        Parameters
        ----------
        timeout_s : float
            In background mode, how long to wait for the writer thread, in seconds.

        Raises
        ------
        BagWriteError
            If closed, if the background thread failed, or on timeout.

        """
        self._check_open()
        if self.background:
            done = threading.Event()
            self._queue.append((-1, done))
            self._has_batch.set()
            if not done.wait(timeout_s):
                raise BagWriteError(f'flush of {self.path} timed out after {timeout_s} s')
            self._check_open()
            return
        with self._lock:
            self._flush_locked(force=True)

    # ------------------------------------------------------------------ threads
    def _flush_loop(self) -> None:
        period = self.flush_period_s
        while not self._stop.wait(period / 5.0):
            try:
                with self._lock:
                    if self._closed:
                        return
                    core = self._core
                    if core.buf and time.monotonic() - core.c_t0 >= period * 0.8:
                        self._flush_locked()
            except BaseException as exc:  # noqa: BLE001 - reported on the next call
                self._error = exc
                return

    def _bg_loop(self) -> None:
        period = self.flush_period_s
        poll = min(0.01, period / 10.0) if period else 0.01
        q = self._queue
        try:
            while True:
                busy = False
                with self._lock:
                    core = self._core
                    n = 0
                    while q and n < 4096:  # release the lock now and then for add_topic()
                        item = q.popleft()
                        busy = True
                        n += 1
                        if item[0] == _BATCH:
                            for cid, log_ns, data in item[1]:
                                core.append(cid, log_ns, log_ns, data)
                            if len(core.buf) >= self.chunk_size:
                                self._flush_locked()
                            continue
                        if item[0] < 0:
                            self._flush_locked(force=True)
                            item[1].set()
                            continue
                        core.append(*item)
                        if len(core.buf) >= self.chunk_size:
                            self._flush_locked()
                    if core.buf and period and time.monotonic() - core.c_t0 >= period * 0.8:
                        self._flush_locked()
                if self._stop.is_set() and not q:
                    return
                if not busy:
                    if self._has_batch.wait(poll):
                        self._has_batch.clear()
        except BaseException as exc:  # noqa: BLE001 - reported on the next call
            self._error = exc
            while q:  # release anybody waiting for a flush
                item = q.popleft()
                if item[0] < 0 and item[0] != _BATCH:
                    item[1].set()

    # ------------------------------------------------------------------ metadata.yaml
    def _metadata(self) -> dict[str, Any]:
        core = self._core
        counts = dict(core.counts)
        start = core.start or 0
        duration = (core.end - core.start) if core.start is not None else 0
        total = core.message_count
        topics = []
        for cid, info in sorted(self._topic_info.items()):
            topics.append({
                'topic_metadata': {
                    'name': info['name'],
                    'type': info['type'],
                    'serialization_format': 'cdr',
                    'offered_qos_profiles': [dict(p) for p in info['qos']],
                    'type_description_hash': info['hash'],
                },
                'message_count': counts.get(cid, 0) - self._pending_count(cid),
            })
        return {
            'version': 9,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': int(duration)},
            'starting_time': {'nanoseconds_since_epoch': int(start)},
            'message_count': int(total),
            'topics_with_message_count': topics,
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [self.mcap_path.name],
            'files': [{
                'path': self.mcap_path.name,
                'starting_time': {'nanoseconds_since_epoch': int(start)},
                'duration': {'nanoseconds': int(duration)},
                'message_count': int(total),
            }],
            'custom_data': dict(self._custom),
            'ros_distro': self._distro,
        }

    def _pending_count(self, cid: int) -> int:
        ix = self._core.idx.get(cid)
        return len(ix) // 2 if ix is not None else 0

    def _write_metadata_yaml(self) -> None:
        meta = self._metadata()
        write_metadata_yaml(self.path, meta)
        self._meta_written_count = meta['message_count']

    # ------------------------------------------------------------------ closing
    def close(self) -> Path:
        """
        Finish the MCAP file (summary, indexes, footer) and rewrite ``metadata.yaml``.

        Idempotent; safe to call from a signal handler or an ``atexit`` hook.

        Returns
        -------
        pathlib.Path
            The bag directory.

        Raises
        ------
        BagWriteError
            If the background thread had failed (the file is then left for ``recover``).

        """
        if self._closed:
            return self.path
        if getattr(self._tls, 'in_write', False):
            # a signal handler interrupted write() in this thread: finish when it returns
            self._close_requested = True
            return self.path
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=60.0)
        with self._lock:
            if self._closed:
                return self.path
            self._closed = True
            self._dropped += len(self._queue)  # writes that raced with close()
            self._queue.clear()
            try:
                if self._error is None:
                    self._core.close_chunk()
                    meta = self._metadata()
                    self._core.finish(yaml.safe_dump(meta, sort_keys=False,
                                                     default_flow_style=False))
                    write_metadata_yaml(self.path, meta)
                else:
                    self._core.abort()
            except BaseException:
                self._core.abort()
                raise
        if self._error is not None:
            raise BagWriteError(f'bag writer of {self.path} failed: {self._error!r}; '
                                f'run `truckseat-bag recover {self.path}`') from self._error
        return self.path

    def _check_open(self) -> None:
        if self._error is not None:
            raise BagWriteError(f'bag writer of {self.path} failed: {self._error!r}')
        if self._closed:
            raise BagWriteError(f'bag writer of {self.path} is closed')

    @property
    def closed(self) -> bool:
        """Return True once :meth:`close` has finished the file."""
        return self._closed

    @property
    def stats(self) -> dict[str, Any]:
        """
        Return the writer's counters (a new dict).

        ``written`` (messages in closed chunks), ``pending`` (in the open chunk), ``queued``
        (background queue depth), ``dropped`` (queue full), ``chunks``, ``bytes`` (file size
        so far, bytes) and ``path``.
        """
        core = self._core
        return {
            'written': core.message_count,
            'pending': core.pending(),
            'queued': len(self._queue),
            'dropped': self._dropped,
            'chunks': core.chunks_written,
            'bytes': core.pos,
            'path': str(self.path),
        }

    def __enter__(self) -> BagWriter:
        """Return self."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the bag."""
        self.close()

    def __repr__(self) -> str:
        """Describe the writer."""
        state = 'closed' if self._closed else 'open'
        return f'BagWriter({str(self.path)!r}, compression={self.compression!r}, {state})'


def write_metadata_yaml(bag_dir: str | os.PathLike, info: Mapping[str, Any]) -> Path:
    """
    Atomically (re)write ``<bag_dir>/metadata.yaml`` from the inner metadata dict.

    Parameters
    ----------
    bag_dir : path
        The bag directory.
    info : mapping
        The ``rosbag2_bagfile_information`` content (version, storage_identifier, …).

    Returns
    -------
    pathlib.Path
        The metadata file's path.

    """
    bag_dir = Path(bag_dir)
    target = bag_dir / 'metadata.yaml'
    tmp = bag_dir / '.metadata.yaml.tmp'
    text = yaml.safe_dump({'rosbag2_bagfile_information': dict(info)}, sort_keys=False,
                          default_flow_style=False)
    with open(tmp, 'w', encoding='utf-8') as fh:
        fh.write(text)
    os.replace(tmp, target)
    return target
