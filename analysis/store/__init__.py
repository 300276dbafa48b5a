"""The store stage: the engines' dumps and contact records (read through
``analysis.common.dumps``) converted into the netCDF store (``netcdf``), every file
written atomically with its digest (``analysis.common.atomic``, ``analysis.common.digests``)."""
