"""The constraints stage: contact states (``states``), their streaming reduction into
constraint observables (``reduction``), percolation and structure."""
