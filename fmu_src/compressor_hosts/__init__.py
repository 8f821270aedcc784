"""compressor_hosts: host-side tools, which drive the FMUs from outside as an FMI host does
(cosim_master.py: the Gauss-Seidel master of the compressor + motor + cylinder system). Nothing of
it travels inside an FMU.
"""
