"""Reading checkpoint and policy files, with one clear error when a file is bad.

:func:`load_checkpoint` wraps ``torch.load``; :func:`unreadable` turns any
loader's exception (``torch.load``, ``torch.jit.load``, onnxruntime) into a
:class:`CheckpointError` that names the file and says what is wrong with it:
missing, empty, truncated (a zip archive whose end is missing: an interrupted
write or copy), not a PyTorch file at all, or missing the keys the caller
needs. The CLI prints that message as one line.
"""

from __future__ import annotations

import lzma
import pathlib
import zipfile
from collections.abc import Iterable
from typing import Any

import torch

ZIP_MAGIC = b"PK\x03\x04"


class CheckpointError(ValueError):
    """A checkpoint or exported-policy file that cannot be used; the message names it."""


def diagnose(path: pathlib.Path) -> str | None:
    """What is wrong with ``path`` as a zip-based PyTorch file, or None if nothing shows."""
    if not path.exists():
        return "no such file"
    if not path.is_file():
        return "not a file"
    size = path.stat().st_size
    if size == 0:
        return "empty file (0 bytes)"
    with path.open("rb") as fh:
        head = fh.read(len(ZIP_MAGIC))
    if head == ZIP_MAGIC and not zipfile.is_zipfile(path):
        return (f"truncated ({size} bytes, the end of its zip archive is missing: the write "
                "or copy was cut off)")
    if head != ZIP_MAGIC:
        return f"not a PyTorch checkpoint ({size} bytes, not a zip archive)"
    return None


def unreadable(path: pathlib.Path | str, exc: BaseException, kind: str = "checkpoint",
               zip_based: bool = True) -> CheckpointError:
    """The error for a ``kind`` file its loader refused with ``exc``.

    ``zip_based``: the format is a zip archive (``torch.save``, TorchScript), so the
    archive itself can be checked; otherwise (ONNX) the loader's own first line is given.
    """
    path = pathlib.Path(path)
    problem = diagnose(path) if zip_based else None
    if problem is None and not path.is_file():
        problem = "no such file"
    if problem is None:
        first = (str(exc).strip().splitlines() or [""])[0]
        # Loaders tend to repeat the path; the message names it once already.
        first = first.replace(str(path), "<file>")[:160]
        guess = "" if zip_based else f"truncated or another format, {path.stat().st_size} bytes; "
        problem = f"cannot be read ({guess}{type(exc).__name__}: {first})"
    return CheckpointError(f"{kind} {path}: {problem}")


def load_checkpoint(path: pathlib.Path | str, keys: Iterable[str] = (),
                    map_location: str | torch.device | None = "cpu",
                    kind: str = "checkpoint") -> dict[str, Any]:
    """``torch.load`` of a dict checkpoint, checked to hold ``keys``; a name ending in
    ``.xz`` is an xz-compressed one (:func:`save_compressed`).

    Raises :class:`CheckpointError` naming the file and the problem; never returns a
    partial result.
    """
    path = pathlib.Path(path)
    compressed = path.suffix == ".xz"
    try:
        if compressed:
            with lzma.open(path, "rb") as fh:
                data = torch.load(fh, map_location=map_location, weights_only=False)
        else:
            data = torch.load(path, map_location=map_location, weights_only=False)
    except Exception as exc:  # any loader failure is a bad file to the user
        if compressed:
            first = (str(exc).strip().splitlines() or [""])[0][:160]
            raise CheckpointError(f"{kind} {path}: cannot be read as an xz-compressed "
                                  f"PyTorch file ({type(exc).__name__}: {first})") from exc
        raise unreadable(path, exc, kind) from exc
    if not isinstance(data, dict):
        raise CheckpointError(f"{kind} {path}: holds a {type(data).__name__}, not a "
                              "checkpoint dict")
    missing = [k for k in keys if k not in data]
    if missing:
        raise CheckpointError(f"{kind} {path}: missing key(s) {', '.join(missing)} (it has "
                              f"{', '.join(map(str, data)) or 'none'}); not a checkpoint of "
                              "this kind")
    return data


def save_compressed(data: Any, path: pathlib.Path | str, preset: int = 6) -> int:
    """``torch.save`` of ``data`` into the xz file ``path`` (written beside and renamed, so
    never half there); returns its size in bytes. A 256-env resume state (7.3 MB) comes
    to 3.0 MB at the default preset: under the repository's 5 MB per file."""
    path = pathlib.Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with lzma.open(tmp, "wb", preset=preset) as fh:
        torch.save(data, fh)
    tmp.replace(path)
    return path.stat().st_size
