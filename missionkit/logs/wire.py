"""Protobuf wire format by hand: varints, framed fields, timestamps, message layouts.

The log's writers pack their protobuf messages themselves (struct and bytes), so a tick's
messages cost a few microseconds and neither writer nor reader needs a protobuf runtime;
this module holds the pieces. :class:`Message` declares a message's fields once: its
``FileDescriptorSet`` (the MCAP schema data) and a decoder come from it.
:class:`FlatRecord` is a message of a ``fixed64 tick`` and doubles, packed and unpacked
by one :class:`struct.Struct`.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "Field",
    "FlatRecord",
    "Message",
    "WireError",
    "pb_bytes",
    "pb_timestamp",
    "pb_varint",
    "read_fields",
    "varint",
]

_ONE_BYTE = tuple(bytes((i,)) for i in range(0x80))


def varint(value: int) -> bytes:
    """A protobuf base-128 varint (a negative value as its 64-bit two's complement)."""
    if 0 <= value < 0x4000:  # lengths and small numbers: one or two bytes
        return _ONE_BYTE[value] if value < 0x80 else bytes((value & 0x7F | 0x80, value >> 7))
    value &= 0xFFFF_FFFF_FFFF_FFFF
    out = bytearray()
    while value > 0x7F:
        out.append(value & 0x7F | 0x80)
        value >>= 7
    out.append(value)
    return bytes(out)


def pb_varint(number: int, value: int) -> bytes:
    """A varint field (wire type 0)."""
    return varint(number << 3) + varint(value)


def pb_bytes(number: int, data: bytes) -> bytes:
    """A length-delimited field (wire type 2): bytes, a string or a nested message."""
    return varint((number << 3) | 2) + varint(len(data)) + data


_NANOS: dict[int, bytes] = {}


def pb_timestamp(ns: int) -> bytes:
    """A ``google.protobuf.Timestamp`` body of a time in nanoseconds (zeros left out)."""
    sec, nsec = divmod(ns, 1_000_000_000)
    nanos = _NANOS.get(nsec)
    if nanos is None:  # a run's ticks fall on a few fractions of a second
        nanos = b"\x10" + varint(nsec) if nsec else b""
        if len(_NANOS) < 1024:
            _NANOS[nsec] = nanos
    return b"\x08" + varint(sec) + nanos if sec else nanos


# FieldDescriptorProto types and labels used here
TYPE_DOUBLE = 1
TYPE_INT64 = 3
TYPE_FIXED64 = 6
TYPE_BOOL = 8
TYPE_STRING = 9
TYPE_MESSAGE = 11
LABEL_OPTIONAL = 1
LABEL_REPEATED = 3


def field_descriptor(name: str, number: int, type_: int, label: int = LABEL_OPTIONAL,
                     type_name: str = "") -> bytes:
    """A ``FieldDescriptorProto`` (name 1, number 3, label 4, type 5, type_name 6)."""
    out = (pb_bytes(1, name.encode()) + pb_varint(3, number) + pb_varint(4, label)
           + pb_varint(5, type_))
    return out + pb_bytes(6, type_name.encode()) if type_name else out


def message_descriptor(name: str, fields: Sequence[bytes],
                       nested: Sequence[bytes] = ()) -> bytes:
    """A ``DescriptorProto`` (name 1, field 2, nested_type 3) of field descriptors."""
    return (pb_bytes(1, name.encode()) + b"".join(pb_bytes(2, f) for f in fields)
            + b"".join(pb_bytes(3, n) for n in nested))


def file_descriptor_set(full_name: str, message: bytes) -> bytes:
    """The ``FileDescriptorSet`` of one proto3 file holding one top-level message.

    Args:
        full_name: ``package.Message``: the file is ``package/Message.proto``.
        message: The message's :func:`message_descriptor`.
    """
    package, _, short = full_name.rpartition(".")
    file = (pb_bytes(1, f"{package}/{short}.proto".encode()) + pb_bytes(2, package.encode())
            + pb_bytes(4, message) + pb_bytes(12, b"proto3"))  # FileDescriptorProto
    return pb_bytes(1, file)  # FileDescriptorSet


class WireError(ValueError):
    """Bytes that are not a protobuf message (of the expected layout)."""


def _read_varint(data: bytes, pos: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        byte = data[pos]
        pos += 1
        value |= (byte & 0x7F) << shift
        if byte < 0x80:
            return value, pos
        shift += 7
        if shift > 63:
            raise WireError("a varint longer than 10 bytes")


def read_fields(data: bytes) -> Iterator[tuple[int, int, Any]]:
    """``(number, wire type, value)`` of each field of a protobuf message, in order.

    A varint comes as an unsigned int, a fixed64 or fixed32 as its bytes, a
    length-delimited field as its bytes.

    Raises:
        WireError: The bytes are not a protobuf message.
    """
    pos, end = 0, len(data)
    try:
        while pos < end:
            key, pos = _read_varint(data, pos)
            number, wire = key >> 3, key & 7
            value: Any
            if wire == 0:
                value, pos = _read_varint(data, pos)
            elif wire == 1:
                value, pos = data[pos:pos + 8], pos + 8
            elif wire == 2:
                size, pos = _read_varint(data, pos)
                value, pos = data[pos:pos + size], pos + size
            elif wire == 5:
                value, pos = data[pos:pos + 4], pos + 4
            else:
                raise WireError(f"field {number}: wire type {wire}")
            if pos > end:
                raise WireError(f"field {number} runs past the end")
            yield number, wire, value
    except IndexError:
        raise WireError("a varint runs past the end") from None


_WIRE = {TYPE_DOUBLE: 1, TYPE_FIXED64: 1, TYPE_INT64: 0, TYPE_BOOL: 0, TYPE_STRING: 2,
         TYPE_MESSAGE: 2}
_DEFAULTS: dict[int, Any] = {TYPE_DOUBLE: 0.0, TYPE_FIXED64: 0, TYPE_INT64: 0, TYPE_BOOL: False,
                             TYPE_STRING: "", TYPE_MESSAGE: None}
_DOUBLE = struct.Struct("<d")


@dataclass(frozen=True)
class Field:
    """One field of a :class:`Message`.

    Attributes:
        number: Field number.
        name: Field name.
        type: ``TYPE_DOUBLE``, ``TYPE_FIXED64``, ``TYPE_INT64``, ``TYPE_BOOL``,
            ``TYPE_STRING`` or ``TYPE_MESSAGE``.
        repeated: A repeated field (decoded as a list).
        message: The nested message of a ``TYPE_MESSAGE`` field.
    """

    number: int
    name: str
    type: int
    repeated: bool = False
    message: Message | None = None


@dataclass(frozen=True)
class Message:
    """A proto3 message layout: its schema for the file and its decoder.

    Attributes:
        name: Full name (``missionkit.Command``); a nested message's is its parent's
            full name, a dot and its own (``missionkit.Command.Thrust``).
        fields: Its fields.
        nested: Messages declared inside it (those its ``TYPE_MESSAGE`` fields use).
    """

    name: str
    fields: tuple[Field, ...]
    nested: tuple[Message, ...] = ()

    def _descriptor(self) -> bytes:
        fields = [field_descriptor(f.name, f.number, f.type,
                                   LABEL_REPEATED if f.repeated else LABEL_OPTIONAL,
                                   "." + f.message.name if f.message is not None else "")
                  for f in self.fields]
        return message_descriptor(self.name.rpartition(".")[2], fields,
                                  [n._descriptor() for n in self.nested])

    def descriptor_set(self) -> bytes:
        """The ``FileDescriptorSet`` of the message (the MCAP schema data)."""
        return file_descriptor_set(self.name, self._descriptor())

    def decode(self, data: bytes) -> dict[str, Any]:
        """A message as a dict of every field (proto3 defaults for those left out).

        Raises:
            WireError: Not a message of this layout.
        """
        by_number = {f.number: f for f in self.fields}
        out: dict[str, Any] = {f.name: [] if f.repeated else _DEFAULTS[f.type]
                               for f in self.fields}
        for number, wire, value in read_fields(data):
            f = by_number.get(number)
            if f is None:
                continue  # a field of a later layout
            if wire != _WIRE[f.type]:
                raise WireError(f"{self.name}.{f.name}: wire type {wire}")
            if f.type == TYPE_DOUBLE:
                v: Any = _DOUBLE.unpack(value)[0]
            elif f.type == TYPE_FIXED64:
                v = int.from_bytes(value, "little")
            elif f.type == TYPE_INT64:
                v = value - (1 << 64) if value >= 1 << 63 else value
            elif f.type == TYPE_BOOL:
                v = bool(value)
            elif f.type == TYPE_STRING:
                try:
                    v = bytes(value).decode()
                except UnicodeDecodeError:
                    raise WireError(f"{self.name}.{f.name}: not UTF-8") from None
            elif f.message is not None:
                v = f.message.decode(value)
            else:
                raise WireError(f"{self.name}.{f.name}: a message field without its layout")
            if f.repeated:
                out[f.name].append(v)
            else:
                out[f.name] = v
        return out


class FlatRecord:
    """A flat protobuf message of a ``fixed64 tick`` (field 1) and doubles (2, 3, ...).

    Every field is written (proto3 readers accept explicit zeros), so one
    :class:`struct.Struct` packs a message: far cheaper than text for the exact floats
    of the per-tick channels, and decoded by any protobuf reader from the schema.

    Args:
        name: Full message name (``missionkit.NavState``).
        fields: Names of the doubles, in field-number order.

    Raises:
        ValueError: More than 14 doubles (the tags would take two bytes).
    """

    def __init__(self, name: str, fields: Sequence[str]) -> None:
        self.name = name
        self.fields = tuple(fields)
        if len(self.fields) > 14:
            raise ValueError(f"{name}: at most 14 doubles (one-byte tags)")
        self.struct = struct.Struct("<BQ" + "Bd" * len(self.fields))
        self.tags = tuple(((i + 2) << 3) | 1 for i in range(len(self.fields)))

    def descriptor_set(self) -> bytes:
        """The ``FileDescriptorSet`` of the message (the MCAP schema data)."""
        fields = [field_descriptor("tick", 1, TYPE_FIXED64)]
        fields += [field_descriptor(f, i + 2, TYPE_DOUBLE) for i, f in enumerate(self.fields)]
        return file_descriptor_set(self.name,
                                   message_descriptor(self.name.rpartition(".")[2], fields))

    def unpack(self, data: bytes) -> dict[str, float | int]:
        """A packed message back as ``{"tick": ..., field: value, ...}``.

        Raises:
            struct.error: ``data`` is not this layout.
        """
        values = self.struct.unpack(data)
        out: dict[str, float | int] = {"tick": values[1]}
        for i, name in enumerate(self.fields):
            out[name] = values[3 + 2 * i]
        return out
