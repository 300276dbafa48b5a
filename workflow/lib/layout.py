"""Where a run's files live inside a scene's results directory: the one spelling of
the layout, for the rules (workflow/rules/common.smk builds its wildcard patterns
from it) and for tools that read results without Snakemake (python -m status)."""

RUN_DIR = "runs/mu{mu}/seed{seed}"
ENGINE_DIR = RUN_DIR + "/engine"
CHUNK_STEM = ENGINE_DIR + "/chunk{chunk}"


def chunk_name(k: int) -> str:
    """The chunk wildcard's value for chunk index ``k``: four digits."""
    return f"{k:04d}"
