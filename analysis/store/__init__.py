"""The store stage: engine dumps and contact records read (``dumps``), converted into
the netCDF store (``netcdf``), every file written atomically with its digest
(``atomic``, ``digests``)."""
