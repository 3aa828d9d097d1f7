"""A bundle archive as checksummed parts: split here, stash, verify and unpack on the GPU machine.

Standard library only: the device side runs under the GPU machine's bare python3
before anything is installed. One archive (``bundle.tar.xz``) is cut into ``n``
parts of about equal size, each in its own folder ``parts/pK/`` next to a copy of
``manifest.json`` (the archive's size and SHA-256, and each part's), so any one
folder is enough to check the part it carries. On the device, ``stash`` copies a
carried part into a folder that survives between calls of a warm machine and
``assemble`` checks every part and the whole, then unpacks into a site folder,
atomically (a folder named ``.tmp`` first, renamed when the archive's checksum
matched) and only once per archive (a second ``assemble`` of the same bundle is a
no-op).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import pathlib
import shutil
import tarfile

MANIFEST = "manifest.json"
STAMP = ".bundle.json"  # in the unpacked site: the manifest it came from
CHUNK = 1 << 20


class BundleError(RuntimeError):
    """A part or the archive is missing or does not match its checksum; the message says which."""


def sha256_file(path: pathlib.Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(CHUNK):
            digest.update(block)
    return digest.hexdigest()


def part_name(archive_name: str, index: int) -> str:
    """``bundle.tar.xz.001`` for part 1 (1-based, as the calls that carry them)."""
    return f"{archive_name}.{index:03d}"


def split_archive(archive: pathlib.Path, parts_root: pathlib.Path, n_parts: int,
                  meta: dict | None = None) -> dict:
    """Cut ``archive`` into ``n_parts`` folders ``parts_root/p1 .. pN``; return the manifest.

    Earlier ``p*`` folders under ``parts_root`` are removed first, so a smaller
    bundle never leaves a stale part behind.
    """
    if n_parts < 1:
        raise ValueError(f"n_parts={n_parts}: need at least one part")
    size = archive.stat().st_size
    per_part = -(-size // n_parts)  # ceil: the last part is the short one
    if parts_root.exists():
        for old in parts_root.glob("p*"):
            if old.is_dir():
                shutil.rmtree(old)
    parts = []
    with open(archive, "rb") as src:
        for k in range(1, n_parts + 1):
            folder = parts_root / f"p{k}"
            folder.mkdir(parents=True, exist_ok=True)
            name = part_name(archive.name, k)
            digest, written = hashlib.sha256(), 0
            with open(folder / name, "wb") as dst:
                while written < per_part and (block := src.read(min(CHUNK, per_part - written))):
                    dst.write(block)
                    digest.update(block)
                    written += len(block)
            parts.append({"index": k, "name": name, "size": written,
                          "sha256": digest.hexdigest()})
    manifest = {**(meta or {}), "archive": archive.name, "size": size,
                "sha256": sha256_file(archive), "parts": parts}
    for k in range(1, n_parts + 1):
        (parts_root / f"p{k}" / MANIFEST).write_text(json.dumps(manifest, indent=1) + "\n")
    return manifest


def read_manifest(folder: pathlib.Path) -> dict:
    path = folder / MANIFEST
    if not path.is_file():
        raise BundleError(f"{path}: no manifest (is {folder} a part folder of `make gpu-bundle`?)")
    return json.loads(path.read_text())


def _check_part(path: pathlib.Path, part: dict) -> None:
    if not path.is_file():
        raise BundleError(f"part {part['index']} ({part['name']}) is missing: {path}")
    if path.stat().st_size != part["size"]:
        raise BundleError(f"part {part['index']} ({path}): {path.stat().st_size} bytes, "
                          f"the manifest says {part['size']} (cut off in transfer?)")
    if sha256_file(path) != part["sha256"]:
        raise BundleError(f"part {part['index']} ({path}): SHA-256 differs from the manifest")


def stash_part(part_dir: pathlib.Path, stash: pathlib.Path) -> dict:
    """Check the part(s) carried in ``part_dir`` and copy them into ``stash``; return
    :func:`stash_status`. A stash holding another bundle's parts is emptied first."""
    manifest = read_manifest(part_dir)
    stash.mkdir(parents=True, exist_ok=True)
    if (stash / MANIFEST).is_file() and read_manifest(stash)["sha256"] != manifest["sha256"]:
        for old in stash.iterdir():
            if old.is_file():
                old.unlink()
    carried = [p for p in manifest["parts"] if (part_dir / p["name"]).exists()]
    if not carried:
        raise BundleError(f"{part_dir}: holds none of the manifest's parts")
    for part in carried:
        _check_part(part_dir / part["name"], part)
        tmp = stash / (part["name"] + ".tmp")
        shutil.copyfile(part_dir / part["name"], tmp)
        os.replace(tmp, stash / part["name"])
    (stash / MANIFEST).write_text(json.dumps(manifest, indent=1) + "\n")
    return stash_status(stash)


def stash_status(stash: pathlib.Path) -> dict:
    """Which parts of the stashed bundle are there (checked by size only; ``assemble``
    checks the hashes)."""
    manifest = read_manifest(stash)
    have, missing = [], []
    for part in manifest["parts"]:
        path = stash / part["name"]
        ok = path.is_file() and path.stat().st_size == part["size"]
        (have if ok else missing).append(part["index"])
    return {"sha256": manifest["sha256"], "have": have, "missing": missing,
            "total": len(manifest["parts"])}


class _Chain(io.RawIOBase):
    """The parts read back to back as one stream, hashing what passes through."""

    def __init__(self, paths: list[pathlib.Path]) -> None:
        self._paths, self._fh = list(paths), None
        self.digest = hashlib.sha256()

    def readable(self) -> bool:
        return True

    def readinto(self, buffer) -> int:
        while True:
            if self._fh is None:
                if not self._paths:
                    return 0
                self._fh = open(self._paths.pop(0), "rb")  # noqa: SIM115 (closed below)
            n = self._fh.readinto(buffer)
            if n:
                self.digest.update(memoryview(buffer)[:n])
                return n
            self._fh.close()
            self._fh = None


def assemble(stash: pathlib.Path, site: pathlib.Path) -> dict:
    """Check every stashed part and the archive's SHA-256, unpack into ``site``; return the
    manifest. Nothing is left in ``site`` unless the whole archive matched."""
    manifest = read_manifest(stash)
    stamp = site / STAMP
    if stamp.is_file() and json.loads(stamp.read_text()).get("sha256") == manifest["sha256"]:
        return manifest  # this bundle is unpacked already
    status = stash_status(stash)
    if status["missing"]:
        raise BundleError(f"parts {status['missing']} of {status['total']} are not in {stash}: "
                          "carry them first (a released machine loses its stash; see PLAN.md)")
    for part in manifest["parts"]:
        _check_part(stash / part["name"], part)
    tmp = site.with_name(site.name + ".tmp")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    stream = _Chain([stash / p["name"] for p in manifest["parts"]])
    mode = "r|xz" if manifest["archive"].endswith(".xz") else "r|"
    with tarfile.open(fileobj=io.BufferedReader(stream, CHUNK), mode=mode) as tar:
        tar.extractall(tmp, filter="data")
    while stream.readinto(bytearray(CHUNK)):  # hash any bytes after the tar's end
        pass
    if stream.digest.hexdigest() != manifest["sha256"]:
        shutil.rmtree(tmp)
        raise BundleError(f"the joined parts' SHA-256 differs from the manifest's "
                          f"({manifest['sha256'][:12]}...): nothing unpacked")
    (tmp / STAMP).write_text(json.dumps(manifest, indent=1) + "\n")
    if site.exists():
        shutil.rmtree(site)
    os.replace(tmp, site)
    return manifest
