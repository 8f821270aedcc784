"""Rewrite tests/data/identity.npz from the current code: only after a deliberate change of the
model's results, said in the commit (python tests/regenerate_identity.py --confirm). It prints,
per case, the columns that changed and their largest relative change."""
import argparse
import tempfile

import numpy as np

from compressor_build.fmus import build_system
import identity_cases


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--confirm", action="store_true", help="really overwrite the stored outputs")
    if not parser.parse_args().confirm:
        raise SystemExit("refusing without --confirm: the stored outputs change only on purpose")
    with tempfile.TemporaryDirectory() as folder:
        build_system(folder)
        cases = identity_cases.run_all(folder)
    old = identity_cases.stored() if identity_cases.STORE.exists() else {}
    for name, columns in cases.items():
        if name not in old:
            print(f"{name}: new")
            continue
        changed, new = [], []
        for column, values in columns.items():
            before = old[name].get(column)
            if before is None or before.shape != values.shape:
                new.append(column)
            elif not np.array_equal(before, values):
                scale = np.max(np.abs(before)) or 1.0
                changed.append(f"{column} {np.max(np.abs(values - before)) / scale:.2e}")
        print(f"{name}: " + ("unchanged" if not changed else "changed (largest change over the largest value): "
                             + ", ".join(changed)) + (f"; new or resized: {', '.join(new)}" if new else ""))
    identity_cases.store(cases)


if __name__ == "__main__":
    main()
