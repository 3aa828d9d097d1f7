"""`make gpu-bundle`: what the GPU check needs beyond the GPU image, cut to fit device calls.

The GPU machine (docs/warp_backend.md, "On a GPU") has Python 3.12, torch 2.11 and
a long list of packages (``scripts/gpu_image_packages.txt``) but no package index,
and each device call carries at most 64 MiB, the working tree included. This
script, run here with network access:

1. **resolve**: walks the project's runtime requirements (every ``pyproject.toml``,
   core's ``warp`` extra included) through each wheel's own ``Requires-Dist``,
   markers evaluated for CPython 3.12 on Linux x86-64; stops at what the image has
   (torch first of all: nothing here may replace it), at the project's own packages
   (they run from the working tree that travels with every call) and at
   :data:`NOT_NEEDED`; versions from ``requirements.lock``;
2. **download**: ``pip download --no-deps --only-binary=:all:`` of each pin for
   cp312 / manylinux x86-64 into ``wheels/`` (kept: a second run downloads nothing);
3. **stage**: ``pip install --no-deps --no-index --target site/`` of those wheels
   (the scratch install this machine can do for another Python), then drops
   :data:`PRUNE` (test data, examples, console scripts for this machine's python);
4. **pack**: ``site/`` as one reproducible tar (sorted, zeroed owners and times),
   xz-compressed with the x86 branch filter (warp.so is mostly x86 code), then
   split into ``parts/p1 .. pN`` (``bundle_parts``) sized so that each part plus
   the working tree fits one call; ``PLAN.md`` says which calls carry which part.

Device side (stdlib only, see ``bundle_parts``): ``stash PART_DIR``, ``assemble``,
``env`` (the exports that put the unpacked site and the tree's packages on the path).

Usage: python scripts/gpu_bundle.py build [--out build/gpu-bundle] [--include NAME]...
       python scripts/gpu_bundle.py plan  [--out build/gpu-bundle]
       python3 scripts/gpu_bundle.py stash PART_DIR [--stash DIR]      (GPU machine)
       python3 scripts/gpu_bundle.py assemble [--stash DIR] [--site DIR] (GPU machine)
       python3 scripts/gpu_bundle.py env [--site DIR]                   (GPU machine)
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import bundle_parts  # beside this script; stdlib only
import devsite

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = ROOT / "build" / "gpu-bundle"
# On the device, inside the copy of the repository: ignored build outputs there are kept
# between the calls of a warm machine (the device tool's own rule), /tmp is not promised.
STASH = ROOT / "build" / "gpu-stash"
SITE = ROOT / "build" / "gpu-site"
DEVSITE = ROOT / "build" / "gpu-devsite"

PYTHON = "3.12"
# manylinux tags pip may take for the GPU machine (x86-64, glibc of Ubuntu 24.04's era);
# pip matches each tag exactly, so every glibc minor a wheel might name is listed.
PLATFORMS = (*(f"manylinux_2_{n}_x86_64" for n in range(39, 16, -1)),
             "manylinux2014_x86_64", "manylinux1_x86_64")
MARKER_ENV = {"python_version": PYTHON, "python_full_version": f"{PYTHON}.3",
              "sys_platform": "linux", "platform_system": "Linux", "os_name": "posix",
              "platform_machine": "x86_64", "implementation_name": "cpython",
              "platform_python_implementation": "CPython"}

# Runtime requirements the GPU check never imports, left out for size (installed size;
# `--include NAME` puts one back). The rehearsal test checks that no stage imports them.
NOT_NEEDED = {
    "dm-control": "bench reference models only (core.bench.reference_models); 116 MB",
    "dm-env": "dm-control's", "dm-tree": "dm-control's", "labmaze": "dm-control's",
    "imageio-ffmpeg": "MP4 writing (render, rollout videos); 165 MB",
    "plotly": "mujoco's sysid extra (its HTML reports); 64 MB", "narwhals": "plotly's",
    "mujoco-studio": "mujoco's Studio viewer and Filament renderer (mujoco.studio); 23 MB",
    "mujoco-studio-wasm": "mujoco-studio's", "websockets": "mujoco-studio's",
}
# Import names of NOT_NEEDED (what the rehearsal test looks for in the stages' modules).
NOT_NEEDED_MODULES = ("dm_control", "dm_env", "tree", "labmaze", "imageio_ffmpeg", "plotly",
                      "narwhals", "mujoco.studio", "mujoco_studio_wasm", "websockets")
# Paths under site/ dropped after the install: never imported by the check.
PRUNE = ("bin", "warp/examples", "warp/tests", "mujoco_warp/test_data")
TREE_MARGIN = 3 << 20  # bytes kept free in each call beside the working tree and one part
CALL_LIMIT = 64 << 20  # what one device call carries


def canonical(name: str) -> str:
    from packaging.utils import canonicalize_name

    return str(canonicalize_name(name))


def read_lock(path: pathlib.Path) -> dict[str, str]:
    """``name -> version`` of a pip ``name==version`` file (comments and blanks skipped)."""
    pins = {}
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line and "==" in line:
            name, version = line.split("==", 1)
            pins[canonical(name)] = version.strip()
    return pins


def image_packages(path: pathlib.Path) -> set[str]:
    names = set()
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            names.add(canonical(line.split()[0]))
    return names


def project_roots(root: pathlib.Path = ROOT) -> tuple[set[str], list[str]]:
    """(own distribution names, their third-party requirements, core's warp extra included)."""
    import tomllib

    own, reqs = set(), []
    for pyproject in devsite.pyprojects(root):
        project = tomllib.loads(pyproject.read_text())["project"]
        own.add(canonical(project["name"]))
        reqs += project.get("dependencies", [])
        reqs += project.get("optional-dependencies", {}).get("warp", [])
    return own, reqs


def wanted(requirement_text: str, extras: set[str]):
    """The requirement if its marker holds on the GPU machine for one of ``extras``."""
    from packaging.requirements import Requirement

    req = Requirement(requirement_text)
    if req.marker is None:
        return req
    for extra in {"", *extras}:
        if req.marker.evaluate({**MARKER_ENV, "extra": extra}):
            return req
    return None


def wheel_requires(wheel: pathlib.Path) -> list[str]:
    """``Requires-Dist`` lines of a wheel's METADATA."""
    import email.parser
    import zipfile

    with zipfile.ZipFile(wheel) as zf:
        meta = next(n for n in zf.namelist() if n.endswith(".dist-info/METADATA"))
        msg = email.parser.Parser().parsestr(zf.read(meta).decode())
    return msg.get_all("Requires-Dist") or []


def find_wheel(wheels: pathlib.Path, name: str, version: str) -> pathlib.Path | None:
    from packaging.utils import parse_wheel_filename

    for path in wheels.glob("*.whl"):
        wname, wversion, _, _ = parse_wheel_filename(path.name)
        if canonical(wname) == name and str(wversion) == version:
            return path
    return None


def download(pins: dict[str, str], wheels: pathlib.Path) -> None:
    """cp312 manylinux wheels of ``pins`` not yet in ``wheels`` (one pip call)."""
    import subprocess

    todo = [f"{n}=={v}" for n, v in sorted(pins.items()) if find_wheel(wheels, n, v) is None]
    if not todo:
        return
    wheels.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "pip", "download", "--quiet", "--no-deps",
           "--only-binary=:all:", "--python-version", PYTHON, "--implementation", "cp",
           *(a for p in PLATFORMS for a in ("--platform", p)), "-d", str(wheels), *todo]
    subprocess.run(cmd, check=True)


def resolve(pins: dict[str, str], roots: list[str], own: set[str], provided: set[str],
            wheels: pathlib.Path, skip: dict[str, str]) -> dict:
    """Walk ``roots`` through the wheels' requirements, level by level (one download each).

    Returns ``{"bundle": {name: version}, "provided": [...], "skipped": {name: why}}``.
    """
    bundle: dict[str, str] = {}
    extras_of: dict[str, set[str]] = {}
    provided_used, skipped = set(), {}
    level = [(r, set()) for r in roots]
    while level:
        found = []
        for text, parent_extras in level:
            req = wanted(text, parent_extras)
            if req is None:
                continue
            name = canonical(req.name)
            if name in own:
                continue
            if name in provided:
                provided_used.add(name)
                continue
            if name in skip:
                skipped[name] = skip[name]
                continue
            if name not in pins:
                raise SystemExit(f"gpu-bundle: {name} ({text}) is not pinned in the lock; "
                                 "run `make lock`")
            if not req.specifier.contains(pins[name], prereleases=True):
                raise SystemExit(f"gpu-bundle: the lock pins {name}=={pins[name]}, "
                                 f"outside {text}")
            new_extras = set(req.extras) - extras_of.get(name, set())
            if name in bundle and not new_extras:
                continue
            extras_of.setdefault(name, set()).update(req.extras)
            bundle[name] = pins[name]
            found.append(name)
        download({n: bundle[n] for n in found}, wheels)
        level = [(r, extras_of[n]) for n in found
                 for r in wheel_requires(find_wheel(wheels, n, bundle[n]))]
    return {"bundle": dict(sorted(bundle.items())), "provided": sorted(provided_used),
            "skipped": dict(sorted(skipped.items()))}


def stage(wheel_paths: list[pathlib.Path], site: pathlib.Path) -> None:
    """Install the wheels into ``site`` for cp312 (no deps, no index), then prune."""
    import shutil
    import subprocess

    if site.exists():
        shutil.rmtree(site)
    cmd = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-index",
           "--no-compile", "--only-binary=:all:", "--python-version", PYTHON,
           "--implementation", "cp", *(a for p in PLATFORMS for a in ("--platform", p)),
           "--target", str(site), *map(str, wheel_paths)]
    subprocess.run(cmd, check=True)
    for rel in PRUNE:
        path = site / rel
        if path.is_dir():
            shutil.rmtree(path)
    for cache in list(site.rglob("__pycache__")):
        shutil.rmtree(cache, ignore_errors=True)


def pack(site: pathlib.Path, archive: pathlib.Path) -> None:
    """``site`` as a reproducible tar, xz with the x86 filter (same files -> same bytes)."""
    import lzma
    import tarfile

    filters = [{"id": lzma.FILTER_X86}, {"id": lzma.FILTER_LZMA2, "preset": 6}]

    def clean(info: tarfile.TarInfo) -> tarfile.TarInfo:
        info.uid = info.gid = 0
        info.uname = info.gname = ""
        info.mtime = 0
        return info

    tmp = archive.with_suffix(".tmp")
    with lzma.open(tmp, "wb", format=lzma.FORMAT_XZ, filters=filters) as xz, \
            tarfile.open(fileobj=xz, mode="w", format=tarfile.PAX_FORMAT) as tar:
        for path in sorted(site.rglob("*")):
            if path.is_file() or path.is_dir():
                tar.add(path, arcname=str(path.relative_to(site)), recursive=False,
                        filter=clean)
    tmp.replace(archive)


def tree_bytes(root: pathlib.Path = ROOT) -> int:
    """Bytes of what every device call carries anyway: tracked and untracked-not-ignored files."""
    import subprocess

    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                         cwd=root, check=True, capture_output=True).stdout
    total = 0
    for rel in filter(None, out.decode().split("\0")):
        path = root / rel
        if path.is_file() and not path.is_symlink():
            total += path.stat().st_size
    return total


def parts_needed(archive_bytes: int, tree: int) -> int:
    room = CALL_LIMIT - tree - TREE_MARGIN
    if room <= 0:
        raise SystemExit(f"gpu-bundle: the working tree alone is {tree / 2**20:.1f} MiB; "
                         "no room for a part in a 64 MiB call")
    return -(-archive_bytes // room)


def build(args) -> None:
    out = args.out
    skip = {n: why for n, why in NOT_NEEDED.items() if n not in set(map(canonical, args.include))}
    lock = ROOT / "requirements.lock"
    pins = read_lock(lock)
    own, roots = project_roots()
    provided = image_packages(ROOT / "scripts" / "gpu_image_packages.txt")
    wheels = out / "wheels"
    resolved = resolve(pins, roots, own, provided, wheels, skip)
    wheel_paths = [find_wheel(wheels, n, v) for n, v in resolved["bundle"].items()]
    key = {"python": PYTHON, "wheels": sorted(p.name for p in wheel_paths), "prune": PRUNE}
    archive = out / "bundle.tar.xz"
    key_file = out / "bundle.key.json"
    if not (archive.exists() and key_file.exists() and json.loads(key_file.read_text()) == key):
        print(f"gpu-bundle: staging {len(wheel_paths)} wheels, then xz (a few minutes) ...",
              flush=True)
        stage(wheel_paths, out / "site")
        pack(out / "site", archive)
        key_file.write_text(json.dumps(key, indent=1) + "\n")
    tree = tree_bytes()
    n = parts_needed(archive.stat().st_size, tree)
    meta = {"python": PYTHON, "lock": lock.name, "packages": resolved["bundle"],
            "image_provides": resolved["provided"], "left_out": resolved["skipped"],
            "pruned": list(PRUNE), "wheel_bytes": sum(p.stat().st_size for p in wheel_paths)}
    old = out / "parts" / "p1" / bundle_parts.MANIFEST
    same = (old.exists() and json.loads(old.read_text()).get("sha256")
            == bundle_parts.sha256_file(archive)
            and len(json.loads(old.read_text())["parts"]) == n)
    manifest = (json.loads(old.read_text()) if same
                else bundle_parts.split_archive(archive, out / "parts", n, meta))
    plan = write_plan(manifest, out, tree)
    print(plan)


def write_plan(manifest: dict, out: pathlib.Path, tree: int) -> str:
    """PLAN.md: the device calls that carry the parts and run the check, in order."""
    rel = out.relative_to(ROOT)
    parts = manifest["parts"]
    lines = [
        "# GPU check: the device calls, in order",
        "",
        f"Bundle {manifest['sha256'][:16]}: {manifest['size'] / 2**20:.1f} MiB in "
        f"{len(parts)} part(s), {len(manifest['packages'])} packages for Python "
        f"{manifest['python']}; working tree {tree / 2**20:.1f} MiB per call.",
        "Make the calls back to back: a machine idle for 30 s is given back and loses",
        "its stash (then start again at call 1). Each call prints what it has.",
        "",
    ]
    for k, part in enumerate(parts, 1):
        carry = f"{rel}/parts/p{part['index']}"
        total = (tree + part["size"]) / 2**20
        if k < len(parts):
            cmd = f"python3 scripts/gpu_bundle.py stash {carry}"
            lines += [f"{k}. carry `[\"{carry}\"]`, timeout_s 120 ({total:.1f} MiB): `{cmd}`"]
        else:
            cmd = f"bash scripts/gpu_check.sh --bundle {carry} --minutes 8.5 $OUT"
            lines += [f"{k}. carry `[\"{carry}\"]`, timeout_s 600 ({total:.1f} MiB): `{cmd}`"]
    lines += [f"{len(parts) + 1}. give_back at once; the files are gpu_check.json, gpu_check.log, "
              "model_<it>.pt, curve.csv, curve.png, terms.csv, gpu_config.yaml "
              "(docs/warp_backend.md, \"The GPU check\")"]
    worst = tree + max(p["size"] for p in parts)
    if worst > CALL_LIMIT - TREE_MARGIN:
        lines += ["", f"WARNING: a call would carry {worst / 2**20:.1f} MiB (64 MiB at most): "
                  "the working tree grew; run `make gpu-bundle` again (it re-splits)."]
    lines += ["", "Left out (not imported by the check): "
              + ", ".join(f"{n} ({why})" for n, why in manifest["left_out"].items()), ""]
    text = "\n".join(lines)
    (out / "PLAN.md").write_text(text)
    return text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="resolve, download, stage, pack and split (here)")
    b.add_argument("--out", type=pathlib.Path, default=OUT)
    b.add_argument("--include", action="append", default=[], metavar="NAME",
                   help="put a NOT_NEEDED package back in")
    p = sub.add_parser("plan", help="print PLAN.md again for the current working tree")
    p.add_argument("--out", type=pathlib.Path, default=OUT)
    s = sub.add_parser("stash", help="(device) check a carried part and keep it")
    s.add_argument("part_dir", type=pathlib.Path)
    s.add_argument("--stash", type=pathlib.Path, default=STASH)
    a = sub.add_parser("assemble", help="(device) check all parts, unpack into the site")
    a.add_argument("--stash", type=pathlib.Path, default=STASH)
    a.add_argument("--site", type=pathlib.Path, default=SITE)
    e = sub.add_parser("env", help="(device) shell exports for the unpacked site")
    e.add_argument("--site", type=pathlib.Path, default=SITE)
    e.add_argument("--devsite", type=pathlib.Path, default=DEVSITE)
    args = parser.parse_args(argv)
    try:
        if args.cmd == "build":
            build(args)
        elif args.cmd == "plan":
            manifest = bundle_parts.read_manifest(args.out / "parts" / "p1")
            print(write_plan(manifest, args.out, tree_bytes()))
        elif args.cmd == "stash":
            status = bundle_parts.stash_part(args.part_dir, args.stash)
            print(f"gpu-bundle stash: parts {status['have']} of {status['total']} here"
                  + (f", still to carry: {status['missing']}" if status["missing"] else
                     ", all there"))
        elif args.cmd == "assemble":
            manifest = bundle_parts.assemble(args.stash, args.site)
            print(f"gpu-bundle: {args.site} holds bundle {manifest['sha256'][:16]} "
                  f"({len(manifest['packages'])} packages)")
        elif args.cmd == "env":
            paths = [str(args.site), *devsite.write(ROOT, args.devsite)]
            print(f"export PYTHONPATH={':'.join(paths)}${{PYTHONPATH:+:$PYTHONPATH}}")
    except bundle_parts.BundleError as err:
        print(f"gpu-bundle: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
