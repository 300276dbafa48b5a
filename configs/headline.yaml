# The headline scene: the paper's Fig. 1 on one 2-core machine, designed from the
# aging-and-size study (docs/studies/aging-size/) and the relaxation scene
# (docs/relaxation/), so that the glass zone's edges and both branches' fits are
# decidable. Budget: at most 4 h on 2 cores, resumable (a killed run goes on with the
# same command): 38 runs of 600 cycles, 22,800 cycles; the planner's estimate is
# 4.4 CPU-hours (2.2 h on 2 cores; the walls' oscillator drive), the relaxation
# scene's measured rate (7,600 cycles an hour on 2 cores, with the slower fix move
# drive) gives 3 h. Measured on the shared machine in December 2026, when it ran
# slower than on the day the planner's rate was taken: 158-186 s of engine loop per
# 100 cycles alone, about 10.5 CPU-hours, 5.5 h on its 2 cores.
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
#   older pack's. Every run keeps 500 cycles after the transient: each tau is that of
#   a pack 100 to 600 cycles old, and a tau beyond 500 is censored.
# - mu: below the zone, 0 to 0.015, where the relaxation scene (same age) found
#   tau_cont of 66 to 320 cycles at 0 to 0.003 and a censored one at 0.01; inside it,
#   0.02 to 0.2; above it from 0.3, so that the power law is fitted only for
#   mu - mu_max <= 0.5 (analysis.report.fits.DECAY_SPAN), and 1.0 as the branch's far
#   anchor.
# - three seeds where the zone's edges are decided (0.006, 0.01, 0.02, 0.2, 0.3) and
#   at mu = 0, two elsewhere: each run is its own packing (seeds in table order).
# - the contact window is the last 100 cycles (window_at end).
scene: headline
sweep:
  runs:
    "0": [600, 600, 600]
    "0.001": [600, 600]
    "0.002": [600, 600]
    "0.003": [600, 600]
    "0.006": [600, 600, 600]
    "0.01": [600, 600, 600]
    "0.015": [600, 600]
    "0.02": [600, 600, 600]
    "0.05": [600, 600]
    "0.1": [600, 600]
    "0.2": [600, 600, 600]
    "0.3": [600, 600, 600]
    "0.4": [600, 600]
    "0.5": [600, 600]
    "0.7": [600, 600]
    "1.0": [600, 600]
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
