"""Write the measured tables of the docs from the benchmark scripts themselves.

A measured table in a docs page sits between two markers that name the command printing it:

    <!-- measured: python benchmarks/simulator/run.py -->
    ...what the command printed, and when and where it ran...
    <!-- end of measured -->

    python benchmarks/record.py docs/speed.md              # run every command of the page, rewrite its blocks
    python benchmarks/record.py docs/speed.md --only vision   # only the commands whose text holds 'vision'
    python benchmarks/record.py --list docs/speed.md       # the commands, nothing run

So a figure in the docs is what a script printed in one run, never a number typed in by hand; the line
under each block says when it ran and how loaded the machine was, which is what the ratios depend on.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"(<!-- measured: (?P<command>.+?) -->\n)(?P<body>.*?)(<!-- end of measured -->)", re.S)


def commands(text: str) -> list[str]:
    """The commands of a page's measured blocks, in page order."""
    return [m.group("command") for m in BLOCK.finditer(text)]


def _argv(command: str) -> list[str]:
    """The command as an argument list, run by this interpreter (so the same virtual environment)."""
    argv = shlex.split(command)
    if argv and argv[0] in ("python", "python3"):
        argv[0] = sys.executable
    return argv


def measure(command: str) -> str:
    """What ``command`` prints, run from the repository root, with a line saying when and where."""
    load = os.getloadavg()[0]
    done = subprocess.run(_argv(command), cwd=ROOT, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f"{command} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    when = time.strftime("%Y-%m-%d", time.gmtime())
    note = f"\n_Measured {when} on {os.cpu_count()} cores, load average {load:.1f} at the start._\n"
    return done.stdout.strip() + "\n" + note


def rewrite(text: str, only: str | None = None) -> str:
    def block(m: re.Match) -> str:
        command = m.group("command")
        if only and only not in command:
            return m.group(0)
        print(f"running {command} ...", file=sys.stderr)
        return m.group(1) + measure(command) + m.group(4)
    return BLOCK.sub(block, text)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("page", type=Path, help="the docs page, e.g. docs/speed.md")
    ap.add_argument("--only", help="run only the commands containing this text")
    ap.add_argument("--list", action="store_true", help="print the page's commands and stop")
    args = ap.parse_args(argv)
    text = args.page.read_text(encoding="utf-8")
    if args.list:
        print("\n".join(commands(text)))
        return 0
    args.page.write_text(rewrite(text, args.only), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
