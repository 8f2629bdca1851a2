"""``jointlang``: run or check a JointLang program from the command line.

Exit status: 0 success, 1 an error in the program (compile or run time), 2 a usage error
(bad flag, unreadable file).  Errors go to stderr, first line ``FILE:LINE:COL: error: MESSAGE``.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import os
import sys
from pathlib import Path

# A program's matrices are small (3x3 transforms, 320x240 pictures go through scipy.ndimage, not
# BLAS), so numpy's BLAS thread pool would only cost start-up: without this line numpy's import
# spends about 0.15 s of CPU starting it, which a grader running hundreds of these pays on every one.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from jointlang_kernel import __version__
from jointlang_kernel.errors import JointLangError


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="jointlang", description="Run JointLang (.jc) programs.")
    p.add_argument("--version", action="version", version=f"jointlang {__version__}")   # read from _version.py
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run = sub.add_parser("run", help="compile and run a program; its output goes to stdout")
    run.add_argument("program", metavar="PROGRAM.jc")
    run.add_argument("--arm", default="two_link_planar", metavar="NAME|PATH",
                     help="the arm to drive: a shipped arm name or an arm .toml file (default: two_link_planar)")
    run.add_argument("--scene", metavar="PATH", help="load this scene file (objects, obstacles, camera) first")
    run.add_argument("--plot", metavar="OUT.png",
                     help="write the joint plots of the run to this PNG, and each ImShow() image "
                          "beside it as OUT-image1.png, OUT-image2.png, ...")
    run.add_argument("--export-m", metavar="OUT.m", help="write the run as a MATLAB/Octave script")
    run.add_argument("--trace", metavar="OUT.png", help="write the hand trace of the run to this PNG")
    check = sub.add_parser("check", help="compile a program without running it")
    check.add_argument("program", metavar="PROGRAM.jc")
    site = sub.add_parser("site", help="write the lecture pages and slides of notebooks, with an index, "
                                       "into a folder that works offline")
    site.add_argument("notebooks", nargs="+", metavar="NOTEBOOK|FOLDER")
    site.add_argument("--out", required=True, metavar="FOLDER")
    return p


def image_path(plot: str, number: int) -> Path:
    """Where --plot OUT.png writes the program's ImShow() image ``number``: OUT-image1.png, OUT-image2.png, ..."""
    out = Path(plot)
    return out.with_name(f"{out.stem}-image{number}{out.suffix or '.png'}")


class _RobotRunner:
    """A Session on the chosen arm; after the run (even one a limit switch stopped) it writes
    --plot, --trace and --export-m, and saves each Plot() figure as PROGRAM-figN.png.  ImShow()
    images go beside the --plot file (``image_path``); without --plot one note says how to get them."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.figures = 0
        self.images = 0
        self.write_failed = False
        with _collector_paused():
            from jointlang_kernel.session import Session

            self.session = Session(args.arm, display=self._display)
        from jointlang_kernel.robot.models import shadowed_file

        local = shadowed_file(args.arm, Path.cwd())
        if local is not None:
            print(f"jointlang: note: --arm {args.arm} is the shipped arm, not the file '{local}' in this folder; "
                  f"to use that file write --arm ./{local}", file=sys.stderr)
        if args.scene:
            self.session.robot.load_scene(args.scene)

    def _display(self, fig) -> None:
        from jointlang_kernel.robot.vision import IMSHOW_LABEL

        if fig.get_label() == IMSHOW_LABEL:
            self.images += 1
            if self.args.plot:
                self._save(fig, image_path(self.args.plot, self.images))
        else:
            self.figures += 1
            self._save(fig, Path(f"{Path(self.args.program).stem}-fig{self.figures}.png"))

    def _save(self, fig, out: Path | str) -> None:
        """Write a figure by the write rule (inside the current folder) and say where; a place that
        cannot be written is reported, and the exit status is 1."""
        from jointlang_kernel.robot.plots import save

        try:
            written = save(fig, out, Path.cwd(), what="jointlang run")
        except JointLangError as err:
            self.write_failed = True
            reason = getattr(err, "reason", None)
            print(f"jointlang: error: {f'cannot write {err.shown}: {reason}' if reason else err.message}",
                  file=sys.stderr)
            return
        print(f"jointlang: wrote {written.relative_to(Path.cwd().resolve()).as_posix()}", file=sys.stderr)

    def execute(self, source: str, filename: str):
        try:
            return self.session.execute(source, filename)
        finally:
            self._write_outputs()

    def _write_outputs(self) -> None:
        """Imports matplotlib only when a plot is asked for: a plain run starts in a fraction of the time."""
        if self.images and not self.args.plot:
            them = "it" if self.images == 1 else "them"
            names = ", ".join(f"OUT-image{i}.png" for i in range(1, min(self.images, 2) + 1))
            print(f"jointlang: ImShow() showed {self.images} image{'s' if self.images > 1 else ''}; "
                  f"add --plot OUT.png to write {them} as {names}{', ...' if self.images > 2 else ''}",
                  file=sys.stderr)
        robot = self.session.robot
        rec = robot.recording if robot.loaded else None   # a program that never used the arm recorded nothing
        wanted = [self.args.plot, self.args.trace, self.args.export_m]
        if rec is None:
            if any(wanted):
                print("jointlang: warning: the program never called StartTimer(), so there is no run to "
                      "plot or export", file=sys.stderr)
            return
        if self.args.plot or self.args.trace:
            from jointlang_kernel.robot import plots
        if self.args.plot:
            self._save(plots.joints_figure(rec), self.args.plot)
        if self.args.trace:
            self._save(plots.trace_figure(rec), self.args.trace)
        if self.args.export_m:
            from jointlang_kernel.robot.mfile import write_m

            write_m(rec, self.args.export_m, Path.cwd(), make_folders=False)


@contextlib.contextmanager
def _collector_paused():
    """Import and build the session with Python's cycle collector off, then freeze what that made.

    The imports (numpy, lark, the language, the arm) make some hundred thousand objects that live as
    long as the process; the collector would walk them again and again while they are made, and at
    every full collection the program's own run triggers.  Frozen, they are never scanned."""
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()
        gc.enable()


def _read(parser: argparse.ArgumentParser, name: str) -> str:
    """The program's text by the read rule (a regular UTF-8 file of at most a few MB); else exit 2."""
    from jointlang_kernel.files import read_text

    if not os.path.lexists(name):
        parser.exit(2, f"jointlang: error: no such file: {name}\n")
    try:
        return read_text(name, what="the program file")
    except JointLangError as err:
        parser.exit(2, f"jointlang: error: {err.message}\n")


def _site(args: argparse.Namespace) -> int:
    from jointlang_kernel.viewer.site import build_site

    try:
        index = build_site(args.notebooks, args.out)
    except JointLangError as err:
        print(f"jointlang: {err.render()}", file=sys.stderr)
        return 1
    print(f"jointlang: wrote {index}", file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command == "site":
        return _site(args)
    source = _read(parser, args.program)
    try:
        if args.command == "check":
            with _collector_paused():
                from jointlang_kernel.session import Session

                session = Session()
            session.interpreter.check(source, args.program)  # knows the robot built-ins
        else:
            runner = _RobotRunner(args)
            runner.execute(source, args.program)
            if runner.write_failed:
                return 1
    except JointLangError as err:
        sys.stdout.flush()
        if err.filename is None:
            err.filename = args.program
        print(err.render(), file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        sys.stdout.flush()
        print(f"{args.program}: interrupted", file=sys.stderr)
        return 130
    finally:
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
