"""``python -m sparsetrav.core.bench.gpu OUT [--minutes 8.5] [--device cuda:0] ...``"""

from sparsetrav.core.bench.gpu.check import main

if __name__ == "__main__":
    raise SystemExit(main())
