"""Protobuf wire format by hand: varints, framed fields, timestamps and flat records.

The log's writers pack their protobuf messages themselves (struct and bytes), so a tick's
messages cost a few microseconds and the writer needs no protobuf runtime; this module
holds the pieces. :class:`FlatRecord` is a message of a ``fixed64 tick`` and doubles,
packed by one :class:`struct.Struct`, with its ``FileDescriptorSet`` (the MCAP schema
data) written by hand as well.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

__all__ = [
    "FlatRecord",
    "pb_bytes",
    "pb_timestamp",
    "pb_varint",
    "varint",
]

_ONE_BYTE = tuple(bytes((i,)) for i in range(0x80))


def varint(value: int) -> bytes:
    """A protobuf base-128 varint (a negative value as its 64-bit two's complement)."""
    if 0 <= value < 0x80:
        return _ONE_BYTE[value]
    value &= 0xFFFF_FFFF_FFFF_FFFF
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def pb_varint(number: int, value: int) -> bytes:
    """A varint field (wire type 0)."""
    return varint(number << 3) + varint(value)


def pb_bytes(number: int, data: bytes) -> bytes:
    """A length-delimited field (wire type 2): bytes, a string or a nested message."""
    return varint((number << 3) | 2) + varint(len(data)) + data


def pb_timestamp(ns: int) -> bytes:
    """A ``google.protobuf.Timestamp`` body of a time in nanoseconds (zeros left out)."""
    sec, nsec = divmod(ns, 1_000_000_000)
    return (b"\x08" + varint(sec) if sec else b"") + (b"\x10" + varint(nsec) if nsec else b"")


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
