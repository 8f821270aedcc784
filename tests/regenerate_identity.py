"""Rewrite tests/data/identity.npz from the current code: only after a deliberate change of the
model's results, said in the commit (python tests/regenerate_identity.py --confirm)."""
import argparse
import tempfile

import numpy as np

from compressor_build.fmus import build_system
import identity_cases


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--confirm", action="store_true", help="really overwrite the stored outputs")
    if not parser.parse_args().confirm:
        raise SystemExit("refusing without --confirm: the stored outputs change only on purpose")
    with tempfile.TemporaryDirectory() as folder:
        build_system(folder)
        cases = identity_cases.run_all(folder)
    old = dict(np.load(identity_cases.STORE)) if identity_cases.STORE.exists() else {}
    for name, values in cases.items():
        same = name in old and old[name].shape == values.shape and np.array_equal(old[name], values)
        print(f"{name}: {'unchanged' if same else 'changed'}")
    np.savez_compressed(identity_cases.STORE, **cases)


if __name__ == "__main__":
    main()
