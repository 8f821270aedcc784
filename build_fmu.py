"""Build compressor.fmu, motor.fmu, cylinder.fmu and compressor_system.ssp into this folder
(or --dest DIR): the command of `compressor_fmi.build`.

    python build_fmu.py [--dest DIR]
"""
from pathlib import Path

from compressor_fmi.build import main

if __name__ == "__main__":
    main(default_dest=Path(__file__).resolve().parent)
