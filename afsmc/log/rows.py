"""Protobuf messages encoded in bulk: all rows of a topic at once, from (N, ...) float arrays.

A log writes five messages per control step; encoding each through a message object costs more
than the physics step. Every message of a data topic has the same fields, so its protobuf wire
bytes are a fixed template (tags, lengths) with float64 slots; numpy fills all rows at once and
the rows are cut from one buffer. Fields whose length varies (varints such as a timestamp's
nanoseconds) are padded to a fixed width and compacted with a mask, in the same pass.

Wire format (protobuf encoding guide): a field is ``tag = (number << 3) | wire_type`` as a
varint, then its value; ``double`` is wire type 1 (8 bytes little-endian); a packed
``repeated double``, a string and a nested message are wire type 2 (a varint length, then the
bytes). Every field is written, zeros included, which every protobuf parser accepts.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["RowEncoder", "tag", "varint", "varint_columns"]

FIXED64, LENGTH_DELIMITED, VARINT = 1, 2, 0


def varint(value: int) -> bytes:
    """One unsigned varint (protobuf base-128, least significant group first)."""
    out = bytearray()
    while True:
        low = value & 0x7F
        value >>= 7
        if value:
            out.append(low | 0x80)
        else:
            out.append(low)
            return bytes(out)


def tag(number: int, wire_type: int) -> bytes:
    return varint((number << 3) | wire_type)


def varint_columns(values: np.ndarray, width: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Varints of ``values`` (N,) non-negative ints: bytes (N, width) left-aligned and lengths
    (N,). ``width`` 5 holds any value below 2**35."""
    v = np.asarray(values, dtype=np.uint64).copy()
    out = np.zeros((len(v), width), dtype=np.uint8)
    length = np.ones(len(v), dtype=np.int64)
    for i in range(width):
        low = (v & np.uint64(0x7F)).astype(np.uint8)
        v >>= np.uint64(7)
        more = v > 0
        out[:, i] = low | (more.astype(np.uint8) << 7)
        length += more
        if not more.any():
            break
    else:
        if (v > 0).any():
            raise ValueError(f"a value needs more than {width} varint bytes")
    return out, length


@dataclass
class RowEncoder:
    """The bytes of N messages with one layout, built part by part in field order.

    ``const(b)`` appends bytes that every row shares, ``doubles(a)`` a (N, k) float64 block,
    ``ragged(cols, lengths)`` a (N, w) block of which row i keeps the first ``lengths[i]`` bytes.
    ``rows()`` returns the N messages as bytes.
    """

    n: int
    _parts: list[tuple[np.ndarray, np.ndarray | None]] = field(default_factory=list)

    def const(self, data: bytes) -> RowEncoder:
        if data:
            row = np.frombuffer(data, dtype=np.uint8)
            self._parts.append((np.broadcast_to(row, (self.n, len(row))), None))
        return self

    def doubles(self, values: np.ndarray) -> RowEncoder:
        block = np.ascontiguousarray(np.asarray(values, dtype="<f8").reshape(self.n, -1))
        self._parts.append((block.view(np.uint8).reshape(self.n, -1), None))
        return self

    def packed_doubles(self, number: int, values: np.ndarray) -> RowEncoder:
        """A packed ``repeated double`` field holding each row of ``values`` (N, k)."""
        k = np.asarray(values).reshape(self.n, -1).shape[1]
        return self.const(tag(number, LENGTH_DELIMITED) + varint(8 * k)).doubles(values)

    def double(self, number: int, values: np.ndarray) -> RowEncoder:
        """A ``double`` field holding ``values`` (N,)."""
        return self.const(tag(number, FIXED64)).doubles(np.asarray(values).reshape(self.n, 1))

    def block(self, cols: np.ndarray) -> RowEncoder:
        """A (N, w) uint8 block: bytes that differ from row to row."""
        self._parts.append((np.asarray(cols, dtype=np.uint8).reshape(self.n, -1), None))
        return self

    def ragged(self, cols: np.ndarray, lengths: np.ndarray) -> RowEncoder:
        self._parts.append((cols, np.asarray(lengths)))
        return self

    def row_lengths(self) -> np.ndarray:
        total = np.zeros(self.n, dtype=np.int64)
        for cols, lengths in self._parts:
            total += cols.shape[1] if lengths is None else lengths
        return total

    def rows(self) -> list[bytes]:
        if self.n == 0:
            return []
        matrix = np.concatenate([cols for cols, _ in self._parts], axis=1)
        if all(lengths is None for _, lengths in self._parts):
            width = matrix.shape[1]
            blob = matrix.tobytes()
            return [blob[i:i + width] for i in range(0, len(blob), width)]
        keep = np.concatenate([
            np.ones(cols.shape, dtype=bool) if lengths is None
            else np.arange(cols.shape[1])[None, :] < lengths[:, None]
            for cols, lengths in self._parts], axis=1)
        blob = matrix[keep].tobytes()
        ends = np.cumsum(self.row_lengths()).tolist()
        starts = [0, *ends[:-1]]
        return [blob[a:b] for a, b in zip(starts, ends, strict=True)]
