"""picgas's Python tools: read its HDF5 outputs and time series into numpy arrays (picgas.io) and
the exact solutions of its Riemann-type scenes (picgas.exact). Needs numpy and h5py; installed
with the library (cmake --install: <prefix>/lib/python3/dist-packages/picgas)."""
from picgas.io import Output, Series, decode, read_output, read_series  # noqa: F401
