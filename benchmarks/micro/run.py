"""Same as `visp-active bench`: python benchmarks/micro/run.py [--json FILE] [--repeats N]."""
import sys

from visp_active.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
