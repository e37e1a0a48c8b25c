"""The ``masst`` command line.

``main(argv=None) -> int`` is the entry point registered in ``pyproject.toml``.
One argparse tree (:func:`build_parser`): each subcommand is registered by one
function in :data:`SUBCOMMANDS` and run by its handler in :mod:`masst.commands`.
``-q``/``--quiet`` and ``--debug`` are accepted before or after the subcommand.
Each subcommand validates its arguments, calls the Python API and prints a
short result; errors print one line ``masst: error: ...`` and return 1 (the
full traceback only with ``--debug``); a bad command line returns 2 (argparse);
``masst batch`` returns 3 when some cases failed and the others are done.
Outputs are written atomically and follow :mod:`masst.io.outputs`.
"""

from __future__ import annotations

import argparse
import sys
import traceback
from pathlib import Path

from .errors import MasstError

__all__ = ["main", "build_parser", "SUBCOMMANDS"]

REFERENCE = "reference"


def _assembly_path(value: str) -> Path:
    """``reference`` names the built-in reference helicopter."""
    if value == REFERENCE:
        from .data_paths import assemblies_dir

        return assemblies_dir() / "reference_helicopter.yaml"
    return Path(value)


def _params(items: list[str] | None) -> dict[str, str]:
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise MasstError(f"parameter {item!r} must be given as name=value")
        out[name.strip()] = value.strip()
    return out


def _global_options(parser: argparse.ArgumentParser, *, in_subcommand: bool) -> None:
    """-q and --debug, accepted before and after the subcommand.

    In a subcommand their default is ``SUPPRESS``: not given there, they leave the
    value set (or defaulted) before the subcommand alone.
    """
    kw = {"default": argparse.SUPPRESS} if in_subcommand else {}
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="print nothing but errors and warnings", **kw)
    parser.add_argument("--debug", action="store_true", help="show full tracebacks on errors",
                        **kw)


def _file_arg(sp) -> None:
    sp.add_argument("file", metavar="FILE",
                    help="assembly file (YAML), 'reference' (the built-in reference "
                         "helicopter) or '-' (read from standard input)")


def _param_arg(sp) -> None:
    sp.add_argument("-p", "--param", action="append", metavar="NAME=VALUE",
                    help="parameter value, with unit if needed (e.g. rotor_speed='300 rpm')")


def _force_arg(sp, what: str = "file") -> None:
    sp.add_argument("--force", action="store_true",
                    help="replace an output file MASST-py did not write" if what == "file"
                    else "write into a non-empty folder that is not a MASST output (its "
                         "other files are left alone)")


# -- one function per subcommand: add(name, help) returns its parser -----------------------

def _add_validate(add) -> None:
    sp = add("validate", "check an assembly file (schema, references, a trial build)")
    _file_arg(sp)
    sp.add_argument("--no-build", action="store_true", help="static checks only")


def _add_build(add) -> None:
    sp = add("build", "assemble the model and write it to HDF5 (.h5) or MATLAB (.mat)")
    _file_arg(sp)
    _param_arg(sp)
    sp.add_argument("-o", "--output", required=True, help="output file (.h5 or .mat)")
    _force_arg(sp)


def _add_sweep(add) -> None:
    sp = add("sweep", "frequency responses of the outputs, to .h5 or .csv ('-': CSV on "
                      "standard output)")
    _file_arg(sp)
    _param_arg(sp)
    sp.add_argument("-o", "--output", required=True,
                    help="output file (.h5 or .csv), or '-' for CSV on standard output")
    _force_arg(sp)


def _add_gvi(add) -> None:
    sp = add("gvi", "vibration indices table and the N_b/rev summary")
    _file_arg(sp)
    _param_arg(sp)
    sp.add_argument("-o", "--output", help="CSV file for the per-frequency indices ('-': "
                                           "standard output, instead of the table)")
    _force_arg(sp)


def _add_stability(add) -> None:
    sp = add("stability", "margins and critical gear ratios of the configured loops")
    _file_arg(sp)
    _param_arg(sp)


def _add_report(add) -> None:
    sp = add("report", "the full report: DIR/index.html with CSV and HDF5")
    _file_arg(sp)
    _param_arg(sp)
    sp.add_argument("-o", "--output", required=True, metavar="DIR", help="report folder")
    _force_arg(sp, "folder")
    sp.add_argument("--serial", action="store_true",
                    help="draw the figures in this process, after the analyses (default: "
                         "in a second process while the analyses run, on 2 or more CPUs)")


def _add_components(add) -> None:
    add("components", "list the component types and library blocks")


def _add_ports(add) -> None:
    sp = add("ports", "every component's DOFs and signals with units, and the inputs left "
                      "unconnected")
    _file_arg(sp)
    sp.add_argument("--json", action="store_true", help="JSON on standard output")


def _add_params(add) -> None:
    sp = add("params", "the parameters: units, defaults, ranges and the components they reach")
    _file_arg(sp)
    sp.add_argument("--json", action="store_true", help="JSON on standard output")


def _add_time(add) -> None:
    from .time_cli import add_time_commands

    add_time_commands(add)


def _add_identify(add) -> None:
    from .identify.cli import EPILOG, add_arguments

    sp = add("identify", "identify a pilot BDFT from test time histories", epilog=EPILOG,
             formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(sp)


def _add_batch(add) -> None:
    from .commands import batch_arguments

    batch_arguments(add("batch", "run a batch design study (YAML study file) on Dask"))


#: the subcommands, in the order of 'masst --help' (a new one: one function, one entry)
SUBCOMMANDS = (_add_validate, _add_build, _add_sweep, _add_gvi, _add_stability, _add_report,
               _add_components, _add_ports, _add_params, _add_time, _add_identify, _add_batch)


def build_parser() -> argparse.ArgumentParser:
    """The whole ``masst`` argument tree."""
    from ._version import __version__

    p = argparse.ArgumentParser(
        prog="masst",
        description="Aeroservoelastic helicopter-pilot models: assemble, sweep, GVI, stability. "
                    "FILE is a YAML assembly file, 'reference' for the built-in reference "
                    "helicopter, or '-' for standard input.",
        epilog="Options -q, --debug may come before or after the command. Exit status: 0 "
               "success, 1 error (one line 'masst: error: ...'), 2 bad command line, 3 some "
               "batch cases failed (the others are done), 130 interrupted. See docs/cli.md.")
    p.add_argument("--version", action="version", version=f"masst (MASST-py) {__version__}")
    _global_options(p, in_subcommand=False)
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add(name, help_, **kw):
        sp = sub.add_parser(name, help=help_, description=help_, **kw)
        _global_options(sp, in_subcommand=True)
        return sp

    for register in SUBCOMMANDS:
        register(add)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (0, 1, 2, 3 or 130, docs/cli.md)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    out = (lambda *a: None) if args.quiet else print
    try:
        from . import commands

        return commands.run(args, out, _assembly_path, _params)
    except KeyboardInterrupt:
        print("masst: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return _closed_stdout()
    except (MasstError, OSError) as exc:
        if args.debug:
            traceback.print_exc()
        text = str(exc)
        print(f"masst: error: {text}", file=sys.stderr)
        return 1


def _closed_stdout() -> int:
    """The reader of our output went away (``masst components | head -1``): a normal end."""
    import os

    # the interpreter flushes stdout at exit: point it at /dev/null so that flush cannot fail
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout is not a real file (tests capture it)
        pass
    finally:
        os.close(devnull)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
