"""docs/config.md, the config keys' page, generated from the schema.

The schema (workflow/schemas/config.schema.yaml) is the one source of every key's
meaning, default and units; this module renders them as the page's table between the
page's fixed prose. ``python -m shear_workflow.config_doc > docs/config.md`` writes
it; a test checks that the committed page is current.
"""

import sys

from shear_workflow import configuration

HEADER = """\
# Config keys

Generated from the schema (`workflow/schemas/config.schema.yaml`, every key's meaning,
default and units) by `python -m shear_workflow.config_doc > docs/config.md`; a test
checks that it is current. Defaults are the paper's values where the paper gives one.
A bad value or unknown key stops the workflow before any job runs, with a message
naming the key and what is allowed (a misspelt key gets a "did you mean"). Numbers
must be finite (`.nan`, `.inf` are refused), integer keys take integers (not `10.0`),
each mu is listed once in any spelling (`0.1` and `"0.10"` are the same mu) and each
seed once, step counts must fit the engine's counter, a run is at most 100000 chunks,
a sweep at most 2000 runs (mu values times seeds: Snakemake's plan of 1000 runs takes
about a minute and grows faster than the runs; the paper's sweep is 71),
`model.n_mobile` is at least 20 and at most 10^7, and the study's `scenes` files must
exist:

```
config error at protocol.compaction_time: inf is not a finite number (NaN and infinity are not allowed); allowed: a number > 0
config error at sweep.mu: 0.1 and '0.10' are the same friction coefficient (mu = 0.1); list each mu once
```

`.venv/bin/shear-check FILE...` reads and validates config files as a run does and
says what each plans (`scene tiny on lammps: 3 runs, mu 0 to 1, 10 cycles at most`),
or names the file, line and key of what is wrong; exit status 2 if one fails.

"""

FOOTER = """
**A new sweep.** Copy a config, change `scene` and the sweep, run it with
`--configfile`. Adding a mu value or a seed to a config re-runs only the new runs
(and the scene table); lengthening `cycles` re-runs only the last, partial chunk of
each run and the new chunks (in its grown last engine job), then the analyses.

Config files are read strictly: a key given twice or a YAML alias (`*name`) is an error
naming the file and line, not the last value silently. Snakemake's own reading of a
file given with `--configfile` comes first, and four things happen there, before the
workflow can say anything: a file that is not there ends in Snakemake's traceback
(`FileNotFoundError: ... 'configs/tiy.yaml'`, its last line); a file it cannot parse
at all (a tab, say) gets only `Config file is not valid JSON or YAML`; a `--config` key
with a dot (`--config sweep.cycles=20`) ends in Snakemake's traceback `Config entry
must start with a valid identifier` (write `--config 'sweep={cycles: 20}'`, which sets
that one key); and a file of nested aliases (a "billion laughs") is expanded by
Snakemake's loader, using gigabytes, before the workflow's reader refuses it.
`shear-check FILE` names a missing file and a syntax error with the file and line, and
refuses an alias at once.
"""

# Sections whose own description is a row, before their keys' rows.
DESCRIBED_SECTIONS = ("speed_vs_error",)


def config_keys(schema: dict):
    """(dotted key, its schema, required) in the schema's order: a section's keys,
    or the top-level key itself when it has none (``scene``, ``engine``)."""
    for section, sub in schema["properties"].items():
        keys = sub.get("properties")
        if not keys or section in DESCRIBED_SECTIONS:
            yield section, sub, section in schema.get("required", ())
        for key, entry in (keys or {}).items():
            yield f"{section}.{key}", entry, key in sub.get("required", ())


def format_default(entry: dict, required: bool) -> str:
    """The default column: ``x-doc-default`` where the default is computed or unset,
    else the schema's default in YAML's spelling."""
    if "x-doc-default" in entry:
        return entry["x-doc-default"]
    if "default" not in entry:
        return "(required)" if required else ""
    value = entry["default"]
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, (list, str)):
        shown = "[" + ", ".join(map(str, value)) + "]" if isinstance(value, list) else value
        return f"`{shown}`"
    return format_number(value)


def format_number(value) -> str:
    """Integers as they are, a whole float with its ".0" (1.0: the key is a float), a
    large or small one as 2e8 rather than 200000000.0 or 2e+08."""
    if isinstance(value, int):
        return str(value)
    if value.is_integer() and abs(value) < 1e5:
        return f"{value:.1f}"
    text = f"{value:g}"
    mantissa, _, exponent = text.partition("e")
    return f"{mantissa}e{int(exponent)}" if exponent else text


def cell(text: str) -> str:
    """A table cell: one line, its pipes escaped."""
    return " ".join(str(text).split()).replace("|", "\\|")


def render(schema: dict) -> str:
    rows = ["| key | default | units | meaning |", "|---|---|---|---|"]
    for key, entry, required in config_keys(schema):
        rows.append(f"| `{key}` | {cell(format_default(entry, required))} "
                    f"| {cell(entry.get('x-units', ''))} | {cell(entry.get('description', ''))} |")
    return HEADER + "\n".join(rows) + "\n" + FOOTER


if __name__ == "__main__":
    sys.stdout.write(render(configuration.load_schema()))
