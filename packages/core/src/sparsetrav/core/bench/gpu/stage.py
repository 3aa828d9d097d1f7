"""One stage of the GPU check in this process: ``python -m sparsetrav.core.bench.gpu.stage
NAME PARAMS.json RESULT.json``.

The result file is rewritten as the stage goes (:class:`~.record.Record`), and
ends with the stage's ``status`` (``ok``, ``interrupted`` or ``error`` with the
message), its wall time and the top-level modules it imported (the rehearsal
test checks that none of them is one the GPU bundle leaves out).
"""

from __future__ import annotations

import importlib
import json
import pathlib
import signal
import sys
import time
import traceback

from sparsetrav.core.bench.gpu.record import Record

STAGES = {"probe": "probe", "parity": "parity", "throughput": "throughput", "burst": "burst"}


def _terminated(signum, frame):
    # SIGTERM (the driver's second signal at a stage's cap) unwinds like an exit, so the
    # record's finally still runs; SIGKILL, the third, leaves what was written last.
    raise SystemExit(128 + signum)


def main(argv: list[str] | None = None) -> int:
    name, params_path, result_path = argv if argv is not None else sys.argv[1:]
    signal.signal(signal.SIGTERM, _terminated)
    params = json.loads(pathlib.Path(params_path).read_text())
    rec = Record(pathlib.Path(result_path))
    start = time.perf_counter()
    rec.update(stage=name, status="running")
    status = 0
    try:
        module = importlib.import_module(f"sparsetrav.core.bench.gpu.{STAGES[name]}")
        module.run(params, rec)
        rec.update(status="ok")
    except KeyboardInterrupt:
        rec.update(status="interrupted")
    except SystemExit:
        rec.update(status="terminated")
        status = 143
    except Exception as exc:
        rec.update(status="error", error=f"{type(exc).__name__}: {exc}"[:2000],
                   traceback=traceback.format_exc()[-4000:])
        traceback.print_exc()
        status = 1
    finally:
        # Top-level modules, and two levels of those whose subpackages ship apart
        # (mujoco.studio is mujoco-studio's).
        names = {m.partition(".")[0] for m in sys.modules}
        names |= {".".join(m.split(".")[:2]) for m in sys.modules if m.startswith("mujoco.")}
        rec.update(stage_wall_s=round(time.perf_counter() - start, 2), modules=sorted(names))
    return status


if __name__ == "__main__":
    raise SystemExit(main())
