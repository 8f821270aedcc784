"""compressor_fmi: what runs inside an FMU, carried whole into each one (with the library
`compressor`): the pythonfmu slaves (slaves/: adapters over the library, no physics), their
failure guard (guard.py) and the Python side of the FMU's own binary (runtime.py). The build is
compressor_build's, the host-side tools are compressor_hosts'.
"""
