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
A crash-tolerant rosbag2 (MCAP storage) writer: a thin layer over ``mcap.writer.Writer``.

``mcap`` writes records, chunks, indexes and summary; this adds the rosbag2 conventions, the
timed flush, the background thread and the signal-safe close (docs/recording.md).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
import json
import logging
import os
from pathlib import Path
import threading
import time
from typing import Any

from mcap.writer import CompressionType, Writer
import yaml

from . import schemas
from .. import __version__
from ..core.paths import claim_output

#: Least seconds between metadata.yaml rewrites after flushes (a YAML dump costs ~15 ms).
METADATA_PERIOD_S = 10.0
COMPRESSIONS = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                'none': CompressionType.NONE}
_LOG = logging.getLogger(__name__)


class BagWriteError(RuntimeError):
    """The writer failed (disk full, closed, background thread died); the message says why."""


class BagWriter:
    """
    Write a rosbag2 bag: ``<path>/metadata.yaml`` (v9) and ``<path>/<name>_0.mcap``.

    Parameters
    ----------
    path : str or os.PathLike
        The bag directory to create. If it exists, ``overwrite`` (the package's one output
        policy, :func:`truckseat_ros.core.paths.claim_output`): ``'refuse'`` raises
        :class:`~truckseat_ros.core.paths.OutputExistsError` (a FileExistsError whose message
        tells ``how`` to choose the others, default the command-line flags ``--rename`` and
        ``--overwrite``), ``'rename'`` picks ``<path>_1``, ... (see :attr:`path`,
        ``renamed``), ``'overwrite'`` replaces the bag (a folder holding anything else than a
        bag's files is refused).
    compression, chunk_size : str, int
        ``'zstd'``, ``'lz4'`` or ``'none'``; uncompressed bytes of a chunk (1 MiB).
    flush_period_s : float or None
        Close the chunk and hand the file to the OS at least this often (None: by size only).
    background, queue_size : bool, int
        :meth:`write` only appends to a queue of ``queue_size`` entries (full: dropped, False
        returned); a thread does the writing.
    custom_data, ros_distro : dict, str
        Extra ``custom_data`` and the ``ros_distro`` (``$ROS_DISTRO``) of ``metadata.yaml``.

    Notes
    -----
    Times are integer nanoseconds; crash safety and the signal-safe :meth:`close`:
    docs/recording.md.

    """

    def __init__(self, path: str | os.PathLike, compression: str = 'zstd',
                 chunk_size: int = 1 << 20, flush_period_s: float | None = 1.0,
                 background: bool = False, overwrite: str = 'refuse',
                 queue_size: int = 100_000, custom_data: Mapping[str, str] | None = None,
                 ros_distro: str | None = None, how: str = '') -> None:
        self.compression = (compression or 'none').lower()
        if self.compression not in COMPRESSIONS:
            raise ValueError(f'compression {compression!r} is not one of zstd, lz4, none')
        if chunk_size <= 0 or (flush_period_s or 0) < 0:
            raise ValueError(f'chunk_size must be > 0 (got {chunk_size}) and flush_period_s '
                             f'>= 0 (got {flush_period_s})')
        asked = Path(os.fspath(path)).expanduser().absolute()
        self.path = claim_output(asked, overwrite, bag=True, how=how)
        self.renamed = self.path != asked
        if self.renamed:
            _LOG.warning('bag path %s exists; writing to %s instead', asked, self.path)
        self.mcap_path = self.path / f'{self.path.name}_0.mcap'
        self.flush_period_s = float(flush_period_s or 0.0)
        self.background = bool(background)
        self._custom = {'truckseat_ros_version': __version__,
                        **{str(k): str(v) for k, v in (custom_data or {}).items()}}
        self._distro = os.environ.get('ROS_DISTRO', '') if ros_distro is None else ros_distro
        self._fh = open(self.mcap_path, 'xb')  # noqa: SIM115 - lives as long as the writer
        self._mcap = Writer(self._fh, chunk_size=int(chunk_size),
                            compression=COMPRESSIONS[self.compression], enable_data_crcs=True)
        self._mcap.start('ros2', f'truckseat_ros/{__version__} '
                                 'truckseat_ros.bag.BagWriter')
        self._fh.flush()
        self._lock = threading.RLock()
        self._tls = threading.local()  # .in_write: this thread is inside a locked call
        self._queue: deque = deque()
        self._queue_size = int(queue_size)
        self._wake, self._stop = threading.Event(), threading.Event()
        self._closed = self._close_requested = False
        self._error: BaseException | None = None
        self._topics: dict[str, int] = {}
        self._info: dict[int, dict[str, Any]] = {}  # channel id: topic_metadata
        self._counts: dict[int, int] = {}  # channel id: messages given to the mcap writer
        self._start, self._end = 1 << 63, -1  # their log-time range
        self._pending = self._dropped = 0  # messages since the last flush; queue drops
        self._flush_due = self._meta_due = 0.0  # monotonic times
        write_metadata_yaml(self.path, self._metadata())
        self._thread = None
        if self.background or self.flush_period_s:
            self._thread = threading.Thread(target=self._run, daemon=True,
                                            name='truckseat-bag-writer')
            self._thread.start()

    # ------------------------------------------------------------------ topics and metadata
    def add_topic(self, name: str, msg_type: str, qos_profiles: Any = None, *,
                  definition: str | None = None, type_hash: str | None = None) -> int:
        """
        Register a topic (schema + channel) and return its channel id (the same id again).

        ``qos_profiles`` as :func:`.schemas.qos_profiles_list` takes them; ``definition`` and
        ``type_hash`` default to :mod:`.schemas`'; ValueError for a topic of another type.
        """
        msg_type = schemas.normalize_type(msg_type)
        if name in self._topics:
            old = self._info[self._topics[name]]['type']
            if old != msg_type:
                raise ValueError(f'topic {name!r} already added with type {old}, not {msg_type}')
            return self._topics[name]
        text = schemas.full_definition(msg_type) if definition is None else definition
        if type_hash is None:
            try:
                type_hash = schemas.type_hash(msg_type)
            except schemas.InterfaceNotFoundError:
                if definition is None:
                    raise
                type_hash = ''
        qos = schemas.qos_profiles_list(qos_profiles)
        meta = {'offered_qos_profiles': yaml.safe_dump(qos, sort_keys=False).rstrip('\n')
                if qos else '', 'topic_type_hash': type_hash}

        def register() -> int:
            sid = next((i['schema'] for i in self._info.values() if i['type'] == msg_type),
                       None) or self._mcap.register_schema(msg_type, 'ros2msg', text.encode())
            cid = self._mcap.register_channel(name, 'cdr', sid, meta)
            self._topics[name], self._counts[cid] = cid, 0
            self._info[cid] = {'name': name, 'type': msg_type, 'serialization_format': 'cdr',
                               'offered_qos_profiles': qos, 'type_description_hash': type_hash,
                               'schema': sid}
            self._flush(force=True)  # metadata.yaml lists every topic, counts of what is on disk
            return cid

        return self._locked(register)

    def add_metadata(self, name: str, data: Mapping[str, Any]) -> None:
        """Write an MCAP metadata record; non-string values are stored as JSON text."""
        if name == 'rosbag2':
            raise ValueError("metadata name 'rosbag2' is reserved for the rosbag2 record")
        flat = {str(k): v if isinstance(v, str) else json.dumps(v, default=str)
                for k, v in dict(data).items()}
        self._locked(lambda: (self._mcap.add_metadata(name, flat), self._fh.flush()))

    @property
    def topics(self) -> dict[str, int]:
        """Map each topic name to its channel id (a copy)."""
        return dict(self._topics)

    # ------------------------------------------------------------------ writing
    def write(self, topic: str | int, data: bytes, log_time_ns: int,
              publish_time_ns: int | None = None) -> bool:
        """Write one serialized message on a topic (name or id); False if the queue was full."""
        cid = self._topics.get(topic, topic)
        if cid not in self._info:
            raise KeyError(f'unknown topic {topic!r}; call add_topic() first')
        t = int(log_time_ns)
        return self._submit([(cid, t, bytes(data), t if publish_time_ns is None
                              else int(publish_time_ns))], False)

    def write_batch(self, items: Sequence[tuple[int, int, bytes]], notify: bool = True) -> bool:
        """Write ``(channel id, log time ns, bytes)`` as one queue entry; False if it was full."""
        batch = [(c, int(t), bytes(d), int(t)) for c, t, d in items]
        if not self._info.keys() >= {b[0] for b in batch}:
            raise KeyError(f'write_batch: unknown channel id in {sorted({b[0] for b in batch})}')
        return self._submit(batch, notify) if batch else True

    def wake(self) -> None:
        """Wake the background thread now to write what is queued (any thread)."""
        self._wake.set()

    def _submit(self, batch: list, notify: bool) -> bool:
        if self._closed or self._error is not None:
            self._check_open()
        if not self.background:
            self._locked(self._add, batch)
            return True
        if len(self._queue) >= self._queue_size:
            self._dropped += len(batch)
            return False
        self._queue.append(batch)
        if self._closed and batch in self._queue:  # a signal-handler close() ran meanwhile
            self._queue.remove(batch)
            self._check_open()
        if notify:
            self._wake.set()
        return True

    def _add(self, batch: list) -> None:
        """Give messages to the mcap writer (lock held); it closes chunks by size."""
        add, counts, lo, hi = self._mcap.add_message, self._counts, self._start, self._end
        for cid, t, data, pub in batch:
            add(cid, t, data, pub)
            counts[cid] += 1
            if t < lo:
                lo = t
            if t > hi:
                hi = t
        self._start, self._end = lo, hi
        if not self._pending:
            self._flush_due = time.monotonic() + 0.8 * self.flush_period_s
        self._pending += len(batch)

    def _drain(self, limit: int = 1 << 62) -> None:
        q = self._queue
        while q and limit:
            self._add(q.popleft())
            limit -= 1

    def flush(self, timeout_s: float = 10.0) -> None:
        """Write what is queued, close the chunk, flush the file, rewrite ``metadata.yaml``."""
        self._locked(lambda: (self._drain(), self._flush(force=True)), timeout_s=timeout_s)

    def _flush(self, force: bool = False) -> None:
        """Close the chunk and flush the file (lock held); metadata.yaml at most so often."""
        self._mcap.flush()
        if force or time.monotonic() >= self._meta_due:
            if not force:
                self._meta_due = time.monotonic() + max(METADATA_PERIOD_S, self.flush_period_s)
            write_metadata_yaml(self.path, self._metadata())
        self._pending = 0  # last: stats()'s pending == 0 means file and metadata.yaml are done

    def _locked(self, fn, *args, timeout_s: float = -1):
        """Call ``fn`` under the lock, flagged so that a signal-handler close() waits for it."""
        self._tls.in_write = True
        try:
            if not self._lock.acquire(timeout=timeout_s):
                raise BagWriteError(f'{self.path}: writer busy for {timeout_s} s')
            try:
                self._check_open()  # a signal-handler close() may have run before the flag
                out = fn(*args)
            finally:
                self._lock.release()
        finally:
            self._tls.in_write = False
        if self._close_requested:
            self.close()
        return out

    def _run(self) -> None:
        """Background and timer thread: drain the queue, flush on time."""
        period = self.flush_period_s
        poll = min(0.01, period / 10 or 0.01) if self.background else period / 5
        try:
            while not (self._stop.is_set() and not self._queue):
                if not self._queue and self._wake.wait(poll):
                    self._wake.clear()
                with self._lock:
                    if self._closed:
                        return
                    self._drain(4096)  # then let add_topic() and flush() in
                    if period and self._pending and time.monotonic() >= self._flush_due:
                        self._flush()
        except BaseException as exc:  # noqa: BLE001 - raised by the next call
            self._error = exc

    # ------------------------------------------------------------------ closing
    def _metadata(self) -> dict[str, Any]:
        topics = [{'topic_metadata': {k: v for k, v in info.items() if k != 'schema'},
                   'message_count': self._counts[cid]} for cid, info in self._info.items()]
        return rosbag2_metadata([(self.mcap_path.name, sum(self._counts.values()),
                                  self._start if self._end >= 0 else None, self._end)],
                                topics, self._custom, self._distro)

    def close(self) -> Path:
        """Finish the file and ``metadata.yaml``; return the bag directory (idempotent)."""
        if self._closed:
            return self.path
        if getattr(self._tls, 'in_write', False):  # interrupted a call of this thread
            self._close_requested = True
            return self.path
        self._stop.set()
        self._wake.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=60.0)
        with self._lock:
            if self._closed:
                return self.path
            self._closed = True
            try:
                if self._error is None:
                    self._drain()
                    meta = self._metadata()
                    self._mcap.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(
                        meta, sort_keys=False)})
                    self._mcap.finish()
                    self._fh.flush()
                    os.fsync(self._fh.fileno())
                    self._pending = 0
                    write_metadata_yaml(self.path, meta)
            finally:
                self._fh.close()
        if self._error is not None:
            raise BagWriteError(f'bag writer of {self.path} failed: {self._error!r}; run '
                                f'`truckseat-bag recover {self.path}`') from self._error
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
        """Return ``written`` (flushed), ``pending``, ``queued``, ``dropped``, ``bytes``."""
        total = sum(self._counts.values())
        return {'written': total - self._pending, 'pending': self._pending,
                'queued': len(self._queue), 'dropped': self._dropped,
                'bytes': self.mcap_path.stat().st_size, 'path': str(self.path)}

    def __enter__(self) -> BagWriter:
        """Return self."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the bag."""
        self.close()


def rosbag2_metadata(files: Sequence[tuple[str, int, int | None, int | None]],
                     topics: list[dict[str, Any]], custom_data: Mapping[str, str],
                     ros_distro: str, compression: tuple[str, str] = ('', '')
                     ) -> dict[str, Any]:
    """
    Return the ``rosbag2_bagfile_information`` (version 9) of a bag.

    ``files``: ``(name, message count, start ns or None if empty, end ns)`` each;
    ``topics``: the ``topics_with_message_count`` entries; ``compression``: format, mode.
    """
    def span(start: int | None, end: int) -> dict[str, dict[str, int]]:
        t0, dt = (0, 0) if start is None else (int(start), int(end - start))
        return {'starting_time': {'nanoseconds_since_epoch': t0}, 'duration': {'nanoseconds': dt}}

    used = [f for f in files if f[2] is not None]
    whole = span(min((f[2] for f in used), default=None), max((f[3] for f in used), default=0))
    return {'version': 9, 'storage_identifier': 'mcap', 'duration': whole['duration'],
            'starting_time': whole['starting_time'],
            'message_count': sum(t['message_count'] for t in topics),
            'topics_with_message_count': topics, 'compression_format': compression[0],
            'compression_mode': compression[1], 'relative_file_paths': [f[0] for f in files],
            'files': [{'path': n, **span(t0, t1), 'message_count': c} for n, c, t0, t1 in files],
            'custom_data': dict(custom_data), 'ros_distro': ros_distro}


def write_metadata_yaml(bag_dir: str | os.PathLike, info: Mapping[str, Any]) -> Path:
    """Atomically (re)write ``<bag_dir>/metadata.yaml`` from the inner metadata dict."""
    target, tmp = Path(bag_dir, 'metadata.yaml'), Path(bag_dir, '.metadata.yaml.tmp')
    tmp.write_text(yaml.safe_dump({'rosbag2_bagfile_information': dict(info)},
                                  sort_keys=False), encoding='utf-8')
    os.replace(tmp, target)
    return target
