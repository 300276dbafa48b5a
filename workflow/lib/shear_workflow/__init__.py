"""The workflow's own code beside the ``analysis`` library: the config and its schema
(``configuration``), the study of a config's runs (``study``), every results path
(``layout``), scheduler requests (``job_resources``), locks, the status table and the
scripts' helpers. The Snakefile and its scripts import it; ``analysis`` never does."""
