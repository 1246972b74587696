"""RunResult -> the log's messages, encoded in bulk: every channel and its messages in time order.

The data topics (one message per logged control step) are built for all rows at once from the
result's arrays (``afsmc.log.rows``); the viewer topics (/tf, /scene, /events) at the viewer rate
by ``afsmc.log.scene``. ``EncodedRun.replay`` hands the messages, in log-time order, to one
logging function per channel: the MCAP file, the live server, or both.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from afsmc.log import contract as S
from afsmc.log.rows import FIXED64, LENGTH_DELIMITED, RowEncoder, tag, varint, varint_columns
from afsmc.log.scene import viewer_messages
from afsmc.sim.result import RunResult
from foxglove import messages as fm

__all__ = ["ChannelSpec", "EncodedRun", "LogFn", "encode_run", "finite_rows"]

LogFn = Callable[[bytes, int], None]


@dataclass(frozen=True)
class ChannelSpec:
    """A channel of the log: topic, protobuf schema name and its FileDescriptorSet."""

    topic: str
    schema_name: str
    schema: bytes
    message_encoding: str = "protobuf"
    schema_encoding: str = "protobuf"


@dataclass
class EncodedRun:
    """The encoded log of a run: channels in ``S.TOPICS`` order, the data topics' messages
    (one per row of ``ns``, the log times in ns) and the viewer messages (ns, topic, bytes)."""

    channels: tuple[ChannelSpec, ...]
    ns: list[int]
    data: dict[str, list[bytes]]
    viewer: list[tuple[int, str, bytes]]
    rows: int  # control steps kept (before thinning): the rows up to the first non-finite one

    @property
    def message_count(self) -> int:
        return len(self.ns) * len(self.data) + len(self.viewer)

    def in_time_order(self) -> Iterator[tuple[int, str, bytes]]:
        """(log_time ns, topic, bytes) of every message, in the order of ``replay``."""
        data = list(self.data.items())
        viewer = self.viewer
        j, nv = 0, len(viewer)
        for k, ns in enumerate(self.ns):
            for topic, msgs in data:
                yield ns, topic, msgs[k]
            while j < nv and viewer[j][0] <= ns:
                yield viewer[j]
                j += 1
        yield from viewer[j:]

    def replay(self, logs: dict[str, LogFn], *, before: Callable[[int], None] | None = None,
               ) -> None:
        """Call ``logs[topic](data, ns)`` for every message in log-time order (at equal times:
        the data topics, then the viewer topics); ``before(ns)`` once per distinct time."""
        data = [(logs[topic], msgs) for topic, msgs in self.data.items()]
        viewer = self.viewer
        j, nv = 0, len(viewer)
        for k, ns in enumerate(self.ns):
            if before is not None:
                before(ns)
            for log, msgs in data:
                log(msgs[k], ns)
            while j < nv and viewer[j][0] <= ns:
                v_ns, topic, payload = viewer[j]
                logs[topic](payload, v_ns)
                j += 1
        for v_ns, topic, payload in viewer[j:]:
            if before is not None:
                before(v_ns)
            logs[topic](payload, v_ns)


def finite_rows(result: RunResult) -> int:
    """Rows up to the first non-finite value: NaN/Inf never reach the file."""
    bad = np.zeros(result.steps, dtype=bool)
    for arr in (result.t, *result.series.values(), *result.terms.values(), result.state):
        if arr.size:
            bad |= ~np.all(np.isfinite(arr.reshape(len(arr), -1)), axis=1)
    return int(np.argmax(bad)) if bad.any() else result.steps


def _fields(enc: RowEncoder, fields: tuple[S.Field, ...], columns: Sequence[np.ndarray],
            first: int = 1) -> RowEncoder:
    for number, (f, values) in enumerate(zip(fields, columns, strict=True), start=first):
        if f.size:
            enc.packed_doubles(number, values)
        else:
            enc.double(number, values)
    return enc


def _varint_field(number: int, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A varint field per row as (N, w) bytes and lengths; left out where the value is 0, as
    proto3 (and foxglove-sdk's encoder) leaves out a zero integer."""
    cols, lengths = varint_columns(values, width=5)
    tag_col = np.full((len(values), 1), tag(number, 0)[0], dtype=np.uint8)
    return np.hstack([tag_col, cols]), np.where(values == 0, 0, 1 + lengths)


def _joint_states(n: int, ns: np.ndarray, q: np.ndarray, qd: np.ndarray,
                  tau: np.ndarray, names: tuple[str, ...] = S.JOINT_NAMES) -> list[bytes]:
    """foxglove.JointStates {timestamp = 1 (seconds = 1, nanos = 2), joints = 2 (name = 1,
    position = 2, velocity = 3, effort = 5)} per row: the bytes foxglove-sdk's own encoder
    writes."""
    parts = [_varint_field(1, ns // 1_000_000_000), _varint_field(2, ns % 1_000_000_000)]
    stamp_len = (parts[0][1] + parts[1][1]).astype(np.uint8)  # < 128: one length byte
    enc = RowEncoder(n).const(tag(1, LENGTH_DELIMITED)).block(stamp_len[:, None])
    for cols, lengths in parts:
        enc.ragged(cols, lengths)
    for i, name in enumerate(names):
        name_field = tag(1, LENGTH_DELIMITED) + varint(len(name)) + name.encode()
        enc.const(tag(2, LENGTH_DELIMITED) + varint(len(name_field) + 27) + name_field)
        enc.double(2, q[:, i]).double(3, qd[:, i]).double(5, tau[:, i])
    return enc.rows()


def _adaptation(n: int, t: np.ndarray, state: np.ndarray, labels: tuple[str, ...]) -> list[bytes]:
    enc = RowEncoder(n).double(1, t)
    body = sum(len(tag(j, FIXED64)) + 8 for j in range(1, len(labels) + 1))
    enc.const(tag(2, LENGTH_DELIMITED) + varint(body))
    for j in range(len(labels)):
        enc.double(j + 1, state[:, j])
    return enc.rows()


_NONE = np.zeros((1 << 24, 0))  # an empty column (a task without orientation), any length


def encode_run(result: RunResult, *, model_xml: str | None = None, every: int = 1,
               viewer_rate: float = 50.0) -> EncodedRun:
    """Every message of ``result``'s log, encoded; the 3D scene is drawn from the arm's model
    (``model_xml``, default ``info["model_xml"]``) with its joints and task axes
    (``afsmc.log.scene``)."""
    info = result.info
    names: tuple[str, ...] = tuple(info.get("joints") or S.JOINT_NAMES)  # type: ignore[arg-type]
    xml = model_xml or info.get("model_xml")
    n = finite_rows(result)
    keep = slice(0, n, max(1, every))
    t = result.t[keep]
    m = len(t)
    ns = np.round(t * 1e9).astype(np.int64)
    col = {k: v[keep] for k, v in result.series.items()}
    terms = tuple(result.terms)
    labels = tuple(result.state_labels)
    data: dict[str, list[bytes]] = {topic: [] for topic in S.DATA_TOPICS} if m == 0 else {
        S.JOINT_STATES: _joint_states(m, ns, col["q"], col["qd"], col["tau"], names),
        S.TASK: _fields(RowEncoder(m), S.task_fields(), [
            t, col["x"], col["x_des"], col["xd"], col["xd_des"], col["e"], col["s"],
            col.get("orientation", _NONE[:m]), col.get("orientation_des", _NONE[:m])]).rows(),
        S.CONTROL: _fields(RowEncoder(m), S.control_fields(terms), [
            t, col["F"], col["tau"], *(result.terms[k][keep] for k in terms)]).rows(),
        S.ADAPTATION: _adaptation(m, t, result.state[keep].reshape(m, len(labels)), labels),
        S.DISTURBANCE: _fields(RowEncoder(m), S.disturbance_fields(), [
            t, col["F_ext"], col["tau_ext"]]).rows(),
    }
    if not xml:
        raise ValueError("encode_run: no model to draw the scene by (model_xml)")
    viewer = viewer_messages(result, n, model_xml=str(xml), viewer_rate=viewer_rate)
    return EncodedRun(channels(terms, labels), ns.tolist(), data, viewer, n)


def channels(term_names: tuple[str, ...], labels: tuple[str, ...]) -> tuple[ChannelSpec, ...]:
    """The log's channels, in ``S.TOPICS`` order."""
    specs = []
    foxglove_schemas: dict[str, Any] = {S.JOINT_STATES: fm.JointStates, S.TF: fm.FrameTransforms,
                        S.SCENE: fm.SceneUpdate, S.EVENTS: fm.Log}
    for topic in S.TOPICS:
        if topic in foxglove_schemas:
            schema = foxglove_schemas[topic].get_schema()
            specs.append(ChannelSpec(topic, schema.name, bytes(schema.data)))
        else:
            specs.append(ChannelSpec(topic, S.SCHEMA_NAMES[topic], S.descriptor_set(
                topic, term_names=term_names, labels=labels)))
    return tuple(specs)
