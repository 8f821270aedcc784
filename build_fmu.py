"""Build compressor.fmu, motor.fmu, cylinder.fmu and compressor_system.ssp into this folder
(or --dest DIR): the command of `compressor_build.fmus`.

    python build_fmu.py [--dest DIR] [--self-contained]
"""
from pathlib import Path

from compressor_build.fmus import main

if __name__ == "__main__":
    main(default_dest=Path(__file__).resolve().parent)
