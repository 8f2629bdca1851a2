"""meshcat's wire format, packed by msgpack's C extension.

meshcat packs each command with u-msgpack-python, which is pure Python: a live run packs a
command per joint at every tick, and the stored view packs a whole replay at the end of each run
(18 ms of the 20 its bundle took for a 3 s run of the two-link arm, while a class's runs all end
together).  msgpack writes the same bytes -- a test packs every kind of command both ways -- in a
small part of the time.  meshcat's typed arrays (``umsgpack.Ext``) become msgpack's ``ExtType``;
anything else umsgpack would refuse is refused here too.
"""

from __future__ import annotations

import msgpack
import umsgpack


def _typed_array(obj):
    if isinstance(obj, umsgpack.Ext):
        return msgpack.ExtType(obj.type, obj.data)
    raise TypeError(f"a meshcat command cannot hold a {type(obj).__name__}")


def pack(lowered) -> bytes:
    """The bytes of a lowered meshcat command (or animation), as ``umsgpack.packb`` writes them."""
    return msgpack.packb(lowered, default=_typed_array, use_bin_type=True, datetime=False)
