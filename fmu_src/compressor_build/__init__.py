"""compressor_build: what runs at build time (`python build_fmu.py`): it packs the FMUs and the
SSP (fmus.py), completes their modelDescription (model_description.py), compiles the FMU's own
FMI 2.0 binary from fmi2/ and the win64 kernel (binaries.py, platforms.py), and collects the
Python runtime a self-contained FMU carries (runtimes.py, windows_python.py). Nothing of it
travels inside an FMU.
"""
