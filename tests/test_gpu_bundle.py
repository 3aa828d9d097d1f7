"""The GPU bundle's plumbing (scripts/gpu_bundle.py, bundle_parts.py, devsite.py), no network.

Split, stash, reassemble and checksum on a small archive; the resolver on fake wheels
(markers for CPython 3.12, extras, what the GPU image provides, what is left out);
the dist-info that puts the tree's packages' entry points on a bare path; the
burst's iteration plan.
"""

from __future__ import annotations

import importlib.util
import io
import json
import pathlib
import subprocess
import sys
import tarfile
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _load(name: str):
    path = ROOT / "scripts" / f"{name}.py"
    sys.path.insert(0, str(path.parent))
    try:
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(path.parent))
    return module


parts = _load("bundle_parts")
bundle = _load("gpu_bundle")
devsite = _load("devsite")


def _archive(tmp_path: pathlib.Path, files: dict[str, bytes]) -> pathlib.Path:
    path = tmp_path / "bundle.tar.xz"
    with tarfile.open(path, "w:xz") as tar:
        for name, data in files.items():
            info = tarfile.TarInfo(name)
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
    return path


@pytest.fixture
def split(tmp_path):
    files = {"pkg/__init__.py": b"X = 1\n", "pkg/data.bin": bytes(range(256)) * 4000,
             "other/mod.py": b"Y = 2\n"}
    archive = _archive(tmp_path, files)
    manifest = parts.split_archive(archive, tmp_path / "parts", 3, {"packages": {"pkg": "1"}})
    return files, archive, manifest, tmp_path


def test_split_stash_assemble_round_trip(split):
    files, archive, manifest, tmp = split
    assert [p["index"] for p in manifest["parts"]] == [1, 2, 3]
    assert sum(p["size"] for p in manifest["parts"]) == archive.stat().st_size
    joined = b"".join((tmp / "parts" / f"p{p['index']}" / p["name"]).read_bytes()
                      for p in manifest["parts"])
    assert joined == archive.read_bytes()
    stash, site = tmp / "stash", tmp / "site"
    for k in (1, 2):
        status = parts.stash_part(tmp / "parts" / f"p{k}", stash)
    assert status["have"] == [1, 2] and status["missing"] == [3]
    with pytest.raises(parts.BundleError, match=r"parts \[3\] of 3"):
        parts.assemble(stash, site)
    assert not site.exists()
    assert parts.stash_part(tmp / "parts" / "p3", stash)["missing"] == []
    got = parts.assemble(stash, site)
    assert got["sha256"] == manifest["sha256"]
    for name, data in files.items():
        assert (site / name).read_bytes() == data
    # Once unpacked, the same bundle is not unpacked again (reruns on a warm machine).
    (site / "pkg" / "__init__.py").write_bytes(b"touched")
    parts.assemble(stash, site)
    assert (site / "pkg" / "__init__.py").read_bytes() == b"touched"


def test_a_corrupt_part_is_refused_and_named(split):
    _, _, manifest, tmp = split
    part = tmp / "parts" / "p2" / manifest["parts"][1]["name"]
    data = bytearray(part.read_bytes())
    data[10] ^= 0xFF
    part.write_bytes(bytes(data))
    with pytest.raises(parts.BundleError, match=r"part 2 .*SHA-256"):
        parts.stash_part(tmp / "parts" / "p2", tmp / "stash")
    part.write_bytes(bytes(data[:-1]))  # and one cut off in transfer
    with pytest.raises(parts.BundleError, match=r"part 2 .*bytes, the manifest says"):
        parts.stash_part(tmp / "parts" / "p2", tmp / "stash")


def test_a_stashed_part_changed_after_stashing_fails_assembly(split):
    _, _, manifest, tmp = split
    stash, site = tmp / "stash", tmp / "site"
    for k in (1, 2, 3):
        parts.stash_part(tmp / "parts" / f"p{k}", stash)
    name = manifest["parts"][0]["name"]
    data = bytearray((stash / name).read_bytes())
    data[-1] ^= 0x01
    (stash / name).write_bytes(bytes(data))
    with pytest.raises(parts.BundleError, match="part 1"):
        parts.assemble(stash, site)
    assert not site.exists() and not site.with_name("site.tmp").exists()


def test_a_new_bundle_replaces_the_stash_of_an_old_one(split, tmp_path):
    _, _, manifest, tmp = split
    stash = tmp / "stash"
    parts.stash_part(tmp / "parts" / "p1", stash)
    other = tmp_path / "other"
    other.mkdir()
    archive = _archive(other, {"new.py": b"Z = 3\n"})
    new = parts.split_archive(archive, other / "parts", 1)
    status = parts.stash_part(other / "parts" / "p1", stash)
    assert status["missing"] == [] and status["total"] == 1
    assert status["sha256"] == new["sha256"] != manifest["sha256"]
    assert sorted(p.name for p in stash.iterdir()) == ["bundle.tar.xz.001", "manifest.json"]
    assert (stash / "bundle.tar.xz.001").read_bytes() == archive.read_bytes()


def test_the_cli_stashes_assembles_and_exports(split):
    _, _, _, tmp = split
    script = str(ROOT / "scripts" / "gpu_bundle.py")
    stash, site = tmp / "stash", tmp / "site"
    out = subprocess.run([sys.executable, script, "stash", str(tmp / "parts" / "p1"),
                          "--stash", str(stash)], capture_output=True, text=True, check=True)
    assert "still to carry: [2, 3]" in out.stdout
    bad = subprocess.run([sys.executable, script, "assemble", "--stash", str(stash), "--site",
                          str(site)], capture_output=True, text=True)
    assert bad.returncode == 2 and "parts [2, 3] of 3" in bad.stderr
    for k in (2, 3):
        subprocess.run([sys.executable, script, "stash", str(tmp / "parts" / f"p{k}"),
                        "--stash", str(stash)], check=True, capture_output=True)
    subprocess.run([sys.executable, script, "assemble", "--stash", str(stash), "--site",
                    str(site)], check=True, capture_output=True)
    assert (site / "other" / "mod.py").read_bytes() == b"Y = 2\n"


def _wheel(folder: pathlib.Path, name: str, version: str, requires: list[str]) -> None:
    dist = name.replace("-", "_")
    meta = "".join(f"Requires-Dist: {r}\n" for r in requires)
    with zipfile.ZipFile(folder / f"{dist}-{version}-py3-none-any.whl", "w") as zf:
        zf.writestr(f"{dist}-{version}.dist-info/METADATA",
                    f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n{meta}")


def test_resolve_follows_markers_extras_and_stops_at_the_image(tmp_path):
    wheels = tmp_path / "wheels"
    wheels.mkdir()
    _wheel(wheels, "sim", "4.0", ["glfw", 'plotly; extra == "sysid"', "torch>=2",
                                  'old-only; python_version < "3.12"'])
    _wheel(wheels, "glfw", "2.1", [])
    _wheel(wheels, "warpish", "1.0", ["numpy", 'winonly; sys_platform == "win32"'])
    pins = {"sim": "4.0", "glfw": "2.1", "warpish": "1.0", "plotly": "7.0"}
    got = bundle.resolve(pins, ["sim[sysid]>=4", "warpish==1.0", "sparsetrav-core"],
                         own={"sparsetrav-core"}, provided={"torch", "numpy"}, wheels=wheels,
                         skip={"plotly": "not imported"})
    assert got["bundle"] == {"glfw": "2.1", "sim": "4.0", "warpish": "1.0"}
    assert got["provided"] == ["numpy", "torch"]
    assert got["skipped"] == {"plotly": "not imported"}
    with pytest.raises(SystemExit, match="not pinned"):
        bundle.resolve({}, ["sim"], set(), set(), wheels, {})
    with pytest.raises(SystemExit, match="outside"):
        bundle.resolve({"sim": "4.0"}, ["sim>=5"], set(), set(), wheels, {})


def test_the_project_roots_and_image_list_leave_torch_to_the_gpu_machine():
    own, roots = bundle.project_roots()
    assert "sparsetrav-core" in own and "sparsetrav-cli" in own
    names = {bundle.canonical(r.split(";")[0].split("[")[0].split("=")[0].split(">")[0]
                              .split("<")[0]) for r in roots}
    assert {"mujoco", "rsl-rl-lib", "mujoco-warp", "warp-lang", "torch"} <= names
    image = bundle.image_packages(ROOT / "scripts" / "gpu_image_packages.txt")
    assert "torch" in image and "numpy" in image and "warp-lang" not in image


def test_devsite_puts_entry_points_and_sources_on_a_bare_path(tmp_path):
    paths = devsite.write(ROOT, tmp_path / "devsite")
    assert str(ROOT / "packages" / "core" / "src") in paths
    code = ("import importlib.metadata as md, json; "
            "eps = md.entry_points(group='sparsetrav'); "
            "print(json.dumps(sorted(e.value for e in eps)))")
    env = {"PYTHONPATH": ":".join(paths), "PATH": "/usr/bin:/bin"}
    # -S: no site-packages, so only the devsite's dist-info can answer.
    out = subprocess.run([sys.executable, "-S", "-c", code], env=env, capture_output=True,
                         text=True, check=True)
    values = json.loads(out.stdout)
    assert "sparsetrav.core.builtin_plugins" in values
    assert "sparsetrav.tasks.brachiation.plugin" in values


def test_parts_needed_leaves_room_for_the_working_tree():
    mib = 1 << 20
    assert bundle.parts_needed(100 * mib, 22 * mib) == 3  # 39 MiB of room per call
    assert bundle.parts_needed(30 * mib, 22 * mib) == 1
    with pytest.raises(SystemExit, match="working tree alone"):
        bundle.parts_needed(mib, 63 * mib)


def test_the_burst_plans_iterations_from_the_measured_throughput():
    from sparsetrav.core.bench.gpu.burst import plan_iterations, save_interval

    # 200 s at 0.85 x 100k env-steps/s, 4096 envs x 24 steps per iteration: 172 iterations.
    assert plan_iterations(200.0, 1e5, 4096, 24) == 172
    assert plan_iterations(200.0, 1e5, 4096, 24, cap=50) == 50
    assert plan_iterations(1.0, 1e5, 4096, 24) == 1
    assert plan_iterations(200.0, None, 4096, 24, cap=7) == 7
    assert save_interval(1e5, 4096, 24) == 31  # ~30 s between checkpoints
    assert save_interval(None, 4096, 24) == 10
