# The headline scene: the paper's Fig. 1 on one 2-core machine, designed from the
# aging-and-size study (docs/studies/aging-size/) and the relaxation scene
# (docs/relaxation/), so that the glass zone's edges and both branches' fits are
# decidable. Budget: at most 4 h on 2 cores, resumable (a killed run goes on with the
# same command).
#
# - N = 1000: at mu = 0 no N = 1000 seed got stuck in 3000 cycles (S1: the one-cycle
#   TMSD stays at 2e-3 to 1e-2 cm^2, never below 1e-4), so this size carries the
#   lower branch; the study's N = 4000 arm sets the same mobility beside it.
# - transient_cycles 100: the one-cycle TMSD falls from 3e-2 to its plateau of about
#   5e-3 cm^2 within 100 cycles (S1 and S1-early); what follows is a slow, seed-
#   dependent drift over thousands of cycles, which no one-machine scene can wait out
#   (docs/studies/aging-size/: the times measured here are those of a pack 100 to 900
#   cycles old).
# - mu: below the zone, 0 to 0.015, where the relaxation scene found tau_cont of 66
#   to 320 cycles at 0 to 0.003 and a censored one at 0.01; inside it, 0.02 to 0.2;
#   above it from 0.3, so that the power law is fitted only for mu - mu_max <= 0.5
#   (analysis.report.fits.DECAY_SPAN), and 1.0 as the branch's far anchor.
# - three seeds where the zone's edges are decided (0.01, 0.015, 0.02, 0.2, 0.3) and at
#   mu = 0, two elsewhere: each run is its own packing (seeds in table order).
# - self-extending: 500 cycles, then a chunk at a time up to 900 until tau_cont and
#   tau_TMSD are measured and the aging test passes (inside the zone they run to 900:
#   censored there is the answer). The contact window is the last 100 cycles of the
#   500 (window_at end, of the shortest length).
scene: headline
sweep:
  runs:
    "0": [500, 500, 500]
    "0.001": [500, 500]
    "0.003": [500, 500]
    "0.006": [500, 500]
    "0.01": [500, 500, 500]
    "0.015": [500, 500, 500]
    "0.02": [500, 500, 500]
    "0.05": [500, 500]
    "0.1": [500, 500]
    "0.2": [500, 500, 500]
    "0.3": [500, 500, 500]
    "0.4": [500, 500]
    "0.5": [500, 500]
    "0.7": [500, 500]
    "1.0": [500, 500]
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
extension:
  max_cycles: 900
  until: [steady, tau_tmsd, tau_cont]
execution:
  chunk_cycles: 100
