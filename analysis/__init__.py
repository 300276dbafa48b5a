"""Pure analysis library for the frictional-disk cyclic-shear workflow.

Functions here take numpy arrays or xarray Datasets (plus explicit parameters) and
return Datasets or numbers. Nothing in this package reads a config file, knows a
results path or imports snakemake.
"""
