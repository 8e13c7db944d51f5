"""Design sweeps: many changed components reanalysed from one CLA package, on dask.distributed.

:mod:`~recla.sweep.spec` reads the variants (a folder of component files, or a TOML spec of
parametric and Monte Carlo changes), :mod:`~recla.sweep.variant` computes one variant's
peaks and trust verdict, :mod:`~recla.sweep.layout` writes a variant's group of the sweep
file, :mod:`~recla.sweep.parts` keeps each finished variant in the side folder,
:mod:`~recla.sweep.store` assembles the sweep file from them, :mod:`~recla.sweep.cluster`
sets up the dask cluster, and :mod:`~recla.sweep.run` orchestrates them on it. The file
layout is in docs/formats.md, the use in docs/sweep.md.
"""
