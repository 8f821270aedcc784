"""Regenerate the committed reference results in models/crosscheck/ - on purpose only.

    python tests/regenerate_references.py --confirm

Builds the FMUs fresh, simulates every case as its .opt says and overwrites <case>_ref.csv. Run it
after a deliberate change of the model, and say in the commit why the references moved.
"""
import argparse
import tempfile

from fmpy.util import write_csv

from compressor_build.fmus import build_system
from reference_check import CASES, REFERENCES, case_files, run_case


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--confirm", action="store_true", help="really overwrite the references")
    args = parser.parse_args(argv)
    if not args.confirm:
        parser.error("references are only regenerated with --confirm")
    with tempfile.TemporaryDirectory() as tmp:
        build_system(tmp)
        for case in CASES:
            opts, inputs = case_files(case)
            result = run_case(case, tmp, opts, inputs)
            path = REFERENCES / case / f"{case}_ref.csv"
            write_csv(str(path), result)
            print(f"{path}: {len(result)} rows")


if __name__ == "__main__":
    main()
