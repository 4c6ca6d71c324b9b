"""``python -m bench [--only SECTION ...] [--out BENCHMARKS.md]``."""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

from bench import SECTIONS, merge

HEADER = (
    "# Benchmarks\n\nWritten by `make bench` (`python -m bench`); each section names the "
    "machine and the date it was measured on. Medians over repeated runs; times are wall "
    "clock.\n"
)


def main() -> None:
    ap = argparse.ArgumentParser(prog="python -m bench")
    ap.add_argument("--only", nargs="*", choices=SECTIONS, help="sections to run (default all)")
    ap.add_argument("--out", default="BENCHMARKS.md")
    args = ap.parse_args()
    out = Path(args.out)
    text = out.read_text() if out.exists() else HEADER
    for name in args.only or SECTIONS:
        try:
            module = importlib.import_module(f"bench.{name}")
        except ModuleNotFoundError as e:
            if e.name == f"bench.{name}":
                print(f"bench: no section {name!r} yet, skipped")
                continue
            raise
        print(f"bench: running {name} ...", flush=True)
        text = merge(text, name, module.run())
        out.write_text(text)  # after every section, so a long run keeps what it measured
    print(f"bench: wrote {out}")


if __name__ == "__main__":
    main()
