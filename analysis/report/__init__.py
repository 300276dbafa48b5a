"""The report stage: the summary table, the claims tested against the paper, the
speed-against-error table, the figures and the report's HTML pages."""
