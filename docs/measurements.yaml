# The measured numbers that the README and the docs quote in more than one place: each
# is measured once, here, with when, how and on what. tests/test_docs.py checks every
# page that quotes one against this file, so a new measurement is one edit here and the
# pages that round it. (Numbers stated in one place only live on their page: docs/cost.md,
# docs/long-runs.md, docs/speed-vs-error.md.) Machine: the project's shared 2-core
# x86_64 box, 24 GiB, unless an entry says otherwise; "loaded" means other jobs shared it.

default_scene:            # bash workflow/setup.sh && .venv/bin/snakemake --cores 2
  wall_s: 707             # 11 min 47 s, clean checkout, from scratch to the report pages
  measured: December 2026, loaded (its first five minutes beside another scene's run)
  disk_gb: 0.7            # du -sh results/default
  runs: 8

relaxation_scene:         # .venv/bin/shear-run --cores 2 --configfile configs/relaxation.yaml
  wall_s: 5820            # 1 h 37 min from scratch, November 2026 at 300c8ea, quiet machine
  cpu_s: 18452            # the sum over its jobs' benchmark files, December 2026 at cb198b8
  disk_gb: 7.5            # du -sh results/relaxation, December 2026 (the window at the end,
                          # the aging series; 4.4 GB in November)

tests:                    # bash workflow/setup.sh --tests && .venv/bin/python -m pytest
  default_count: 1310     # .venv/bin/python -m pytest --collect-only -q | tail -1
  default_minutes: [23, 49]  # 23 min 29 s idle (1124 tests), 49 min loaded (1286, load 5-7), 27 min (1310), 24 Dec 2026
  fast_count: 1226        # .venv/bin/python -m pytest -m fast --collect-only -q
  fast_minutes: 5         # typical; 5 to 13 min on the loaded machine
  user_setup_s: 90        # workflow/setup.sh --user into an empty venv from PyPI (93 s, 23 Dec 2026)

paper_sweep:              # configs/paper.yaml; benchmarks/paper_cost.py and plan_paper.py
  dry_run_s: 18           # snakemake -n, quiet machine, median of 2
  disk_tb: 0.42
  disk_gb_6e4_cycles: 1.7
  disk_gb_9e5_cycles: 19.3

headline_scene:           # .venv/bin/shear-run --cores 2 --configfile configs/headline.yaml
  wall_s: 8101            # 2 h 15 min from scratch to the report, 24 Dec 2026 at 6eb6ce4, one
                          # restart (a minute lost), the machine otherwise free
  cpu_s: 10411            # the sum of cpu_time over its jobs' benchmark files
  disk_gb: 2.8            # du -sh results/headline
