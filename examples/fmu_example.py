"""What the example scripts that run compressor.fmu share: their command line (--fmu,
--parameter-set, --out, --stop-time), finding the FMU and the `parameter_set` start value."""
import argparse
from pathlib import Path

from compressor.parameters import load_parameters

ROOT = Path(__file__).resolve().parents[1]


def find_fmu(path):
    """The FMU to run: `path` if given, else compressor.fmu of this repository, else of the current folder."""
    candidates = [Path(path)] if path else [ROOT / "compressor.fmu", Path.cwd() / "compressor.fmu"]
    for candidate in candidates:
        if candidate.is_file():
            return candidate.resolve()
    raise SystemExit(f"no FMU at {' or '.join(str(c) for c in candidates)}: build it with "
                     f"`python {ROOT / 'build_fmu.py'}` or pass --fmu PATH")


def parameter_set_value(name_or_path):
    """The FMU's `parameter_set` string: a bundled name as is, a file as its absolute path."""
    return str(Path(name_or_path).resolve()) if Path(name_or_path).suffix == ".toml" else name_or_path


def setup(description, default_set, argv, stop_time=None, stop_time_help=None):
    """Parse the command line; returns (args, the FMU's path, the parameter set, the output folder,
    created). A bad parameter set is reported here, with every problem in it."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--fmu", help="compressor.fmu to run (default: the repository's build)")
    parser.add_argument("--parameter-set", default=default_set,
                        help=f"a bundled parameter set's name or the path of a .toml file (default: {default_set})")
    parser.add_argument("--out", default="out", help="output folder (default: ./out)")
    parser.add_argument("--stop-time", type=float, default=stop_time,
                        help=stop_time_help or f"simulated time (s; default {stop_time:g})")
    args = parser.parse_args(argv)
    fmu = find_fmu(args.fmu)
    params = load_parameters(args.parameter_set)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    return args, fmu, params, out
