# The headline scene: the paper's Fig. 1 on one 2-core machine, designed from the
# aging-and-size study (docs/studies/aging-size/) and the relaxation scene
# (docs/relaxation/), so that the glass zone's edges and both branches' fits are
# decidable in one sitting. Resumable (a killed run goes on with the same command):
# 38 runs, 16,900 cycles; the planner's estimate is 3.4 CPU-hours (1.7 h on 2 cores).
# Measured: docs/headline/ (76-80 s of engine loop per 100 cycles of 1211 atoms on
# the 2-core machine in December 2026). Each run's length is what its mu needs, so
# that the scene fits in about two hours on 2 cores:
#
# - N = 1000: at mu = 0 no N = 1000 seed got stuck in 3000 cycles (S1: the one-cycle
#   TMSD stays at 2e-3 to 1e-2 cm^2, never below 1e-4), so this size carries the
#   lower branch; the study's N = 4000 arm sets the same mobility beside it.
# - transient_cycles 100: the one-cycle TMSD falls from 3e-2 to its plateau of about
#   5e-3 cm^2 within 100 cycles (S1 and S1-early); what follows is a slow, seed-
#   dependent drift over thousands of cycles, which no one-machine scene can wait out.
# - equal age, no self-extension: at mu = 0 tau_cont grows with the age of the pack
#   it is measured in (S1, 400-cycle windows: 58, 81, 129, 282 and > 400 cycles at
#   ages 0, 400, 1000, 1800 and 2600 for seed 12; docs/studies/aging-size/
#   tau_by_age.csv), so a run extended until its tau is measured would measure an
#   older pack's. A tau beyond a run's kept cycles is censored.
# - run lengths: 500 cycles (400 kept) below the zone and at its edges 0.02 and 0.2,
#   where the relaxation scene found tau_cont of 66 to 320 cycles; 400 (300 kept)
#   inside it (0.05, 0.1: the zone test's aged half is 150 cycles, lags 15 to 150)
#   and just above it (0.3, 0.4); 300 (200 kept) from 0.5, where tau_cont is 14 to
#   49 cycles (relaxation scene), measured four times over.
# - mu: below the zone, 0 to 0.015; inside it, 0.02 to 0.2; above it from 0.3, so
#   that the power law is fitted only for mu - mu_max <= 0.5
#   (analysis.report.fits.DECAY_SPAN), and 1.0 as the branch's far anchor.
# - three seeds where the zone's edges are decided (0.006, 0.01, 0.02, 0.2, 0.3) and
#   at mu = 0, two elsewhere: each run is its own packing (seeds in table order: a
#   run removed from the middle renumbers every later one).
# - the contact window is the last 100 cycles of each run (window_at end).
scene: headline
sweep:
  runs:
    "0": [500, 500, 500]
    "0.001": [500, 500]
    "0.002": [500, 500]
    "0.003": [500, 500]
    "0.006": [500, 500, 500]
    "0.01": [500, 500, 500]
    "0.015": [500, 500]
    "0.02": [500, 500, 500]
    "0.05": [400, 400]
    "0.1": [400, 400]
    "0.2": [500, 500, 500]
    "0.3": [400, 400, 400]
    "0.4": [400, 400]
    "0.5": [300, 300]
    "0.7": [300, 300]
    "1.0": [300, 300]
model:
  n_mobile: 1000
protocol:
  strain_rate: 0.5        # T = 0.4 s, the relaxation scene's drive
  timestep: 8.0e-5        # 5000 steps a cycle
  compaction_time: 0.6
  settle_time: 0.1
sampling:
  transient_cycles: 100
  window_cycles: 100
  window_at: end
  samples_per_cycle: 100
  keep_contact_samples: false
execution:
  chunk_cycles: 100
