"""Read what survives of an MCAP file that was never closed (no summary, footer or metadata.yaml).

rosbags' reader needs the footer magic and the bag's ``metadata.yaml``, which a
killed recorder never writes. This scanner walks the records from the start:
schema (0x03) and channel (0x04) records, messages (0x05) at top level or
inside chunks (0x06, zstd/lz4/none, decompressed by rosbags' own routine), and
stops at the first record that runs past the end of the file (the torn tail).
"""

from __future__ import annotations

import pathlib
import struct
from dataclasses import dataclass, field

_MAGIC = b"\x89MCAP0\r\n"


@dataclass
class ScanResult:
    """Messages recovered from one MCAP file.

    Attributes:
        channels: channel id -> (topic, message type).
        messages: ``(channel id, log time ns, CDR bytes)`` in file order.
        complete: the file ended with a footer (it was closed properly).
        torn_bytes: bytes after the last complete record (0 when none).
    """

    channels: dict[int, tuple[str, str]] = field(default_factory=dict)
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)
    complete: bool = False
    torn_bytes: int = 0


def _string(buf: bytes, pos: int) -> tuple[str, int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    return buf[pos + 4:pos + 4 + n].decode(), pos + 4 + n


def _records(buf: bytes, result: ScanResult, schemas: dict[int, str], top: bool) -> int:
    """Parse records of ``buf``; returns the offset after the last complete one."""
    from rosbags.rosbag2.storage_mcap import decompress

    pos = 0
    while pos + 9 <= len(buf):
        op = buf[pos]
        (length,) = struct.unpack_from("<Q", buf, pos + 1)
        start, end = pos + 9, pos + 9 + length
        if end > len(buf):
            break  # torn record: the process died while writing it
        body = buf[start:end]
        if op == 0x03:
            (sid,) = struct.unpack_from("<H", body, 0)
            schemas[sid], _ = _string(body, 2)
        elif op == 0x04:
            cid, sid = struct.unpack_from("<HH", body, 0)
            topic, _ = _string(body, 4)
            result.channels[cid] = (topic, schemas.get(sid, ""))
        elif op == 0x05:
            (cid,) = struct.unpack_from("<H", body, 0)
            (log_time,) = struct.unpack_from("<Q", body, 6)
            result.messages.append((cid, log_time, bytes(body[22:])))
        elif op == 0x06 and top:
            size, crc = struct.unpack_from("<QI", body, 16)
            compression, p = _string(body, 28)
            (csize,) = struct.unpack_from("<Q", body, p)
            inner = decompress(bytes(body[p + 8:p + 8 + csize]), compression, size, crc)
            _records(inner, result, schemas, top=False)
        elif op == 0x02 and top:
            result.complete = True
        pos = end
    return pos


def scan_mcap(path: str | pathlib.Path) -> ScanResult:
    """Every message of the complete records of ``path`` (an MCAP file, possibly truncated)."""
    data = pathlib.Path(path).read_bytes()
    if not data.startswith(_MAGIC):
        raise ValueError(f"{path}: not an MCAP file (the first 8 bytes are not the MCAP magic)")
    result = ScanResult()
    body = data[len(_MAGIC):]
    end = _records(body, result, {}, top=True)
    tail = body[end:]
    result.torn_bytes = 0 if tail in (b"", _MAGIC) else len(tail)
    return result
