"""`make gpu-bundle-check`: the built bundle end to end under a Python 3.12 here, as the GPU will.

Run with a CPython 3.12 (not the project's venv): each part folder is stashed into a
scratch stash as the device calls do, the parts are checked and unpacked into a
scratch site (``bundle_parts``, the code the GPU machine runs), and then, in a
fresh ``python3.12 -S`` with only that site and a stand-in for the GPU image's
packages on the path, mujoco, warp and mujoco_warp import and one mujoco_warp
step runs on warp's CPU device. The stand-in (numpy, absl-py, etils and what
they need) is pip-installed once into ``STANDIN``; torch is not (no cp312 CPU
torch here), so the packages that import torch (rsl-rl, tensordict) are only
checked to be there.

Usage: python3.12 scripts/gpu_bundle_selftest.py [--out build/gpu-bundle]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import shutil
import subprocess
import sys
import textwrap

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import bundle_parts

STANDIN_PACKAGES = ("numpy", "absl-py", "etils[epath]", "typing-extensions")
PRESENT_ONLY = ("rsl_rl", "tensordict", "trimesh", "rosbags", "git")
STEP = textwrap.dedent("""
    import mujoco, mujoco_warp as mjw, warp as wp
    wp.config.quiet = True
    m = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><geom type="plane" size="1 1 .1"/>'
        '<body pos="0 0 .5"><freejoint/><geom type="sphere" size=".1"/></body>'
        '</worldbody></mujoco>')
    with wp.ScopedDevice("cpu"):
        mm = mjw.put_model(m)
        d = mjw.make_data(m, nworld=2)
        for _ in range(5):
            mjw.step(mm, d)
    print("mujoco", mujoco.__version__, "warp", wp.__version__, "mujoco_warp step ok, z =",
          round(float(d.qpos.numpy()[0, 2]), 4))
""")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("build/gpu-bundle"))
    args = parser.parse_args(argv)
    if sys.version_info[:2] != (3, 12):
        print(f"gpu-bundle-check: needs CPython 3.12, this is {sys.version.split()[0]}")
        return 2
    scratch = args.out / "selftest"
    if scratch.exists():
        shutil.rmtree(scratch)
    stash, site, standin = scratch / "stash", scratch / "site", args.out / "standin"
    for part_dir in sorted((args.out / "parts").glob("p*")):
        status = bundle_parts.stash_part(part_dir, stash)
        print(f"stashed {part_dir.name}: have {status['have']} of {status['total']}")
    manifest = bundle_parts.assemble(stash, site)
    print(f"unpacked {manifest['sha256'][:16]} into {site}")
    if not standin.exists():
        subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--target",
                        str(standin), *STANDIN_PACKAGES], check=True)
    for name in PRESENT_ONLY:  # a folder (rosbags is a namespace package: no __init__.py)
        if not any((site / name).rglob("*.py")):
            print(f"missing from the site: {name}")
            return 1
    env = {"PYTHONPATH": f"{site}:{standin}", "PATH": "/usr/bin:/bin", "MUJOCO_GL": "disable",
           # The make target's kernel cache (warp's cache is per warp version, not per Python).
           "WARP_CACHE_PATH": os.environ.get("WARP_CACHE_PATH", str(scratch / "warp-cache"))}
    return subprocess.run([sys.executable, "-S", "-c", STEP], env=env).returncode


if __name__ == "__main__":
    raise SystemExit(main())
