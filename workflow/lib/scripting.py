"""What every workflow script needs from Snakemake's ``snakemake`` object, in one place,
so the scripts themselves stay a few lines that call analysis/."""

import contextlib
import logging
import sys
import traceback
from pathlib import Path

import configuration

ROOT = Path(__file__).resolve().parents[2]
TEMPLATE_ROOT = ROOT / "templates"


def run_from_wildcards(smk):
    """(validated config, RunSpec) of the run named by the job's mu and seed wildcards."""
    cfg, _ = configuration.validate(smk.config)
    runs = {(r.mu_label, str(r.seed)): r for r in configuration.expand_runs(cfg)}
    run = runs[(smk.wildcards.mu, smk.wildcards.seed)]
    spec = configuration.run_spec(cfg, run)
    return cfg, spec.__class__(**{**vars(spec), "ranks": smk.threads})


@contextlib.contextmanager
def script_log(path):
    """Log to ``path``; an exception is written there in full and re-raised, so the
    Snakemake log shows the message that names the problem."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    logging.basicConfig(filename=path, level=logging.INFO, force=True,
                        format="%(asctime)s %(levelname)s %(message)s")
    try:
        yield logging.getLogger("workflow")
    except Exception as err:
        logging.error("%s\n%s", err, traceback.format_exc())
        print(f"error: {err}", file=sys.stderr)
        raise
