# The paper's sweep: Extended Data Table I, paper scene (N = 10^4, every Methods
# parameter at its default, see workflow/schemas/config.schema.yaml). Each listed
# cycle count is one run with its own random initial packing (seeds 1..71 in table
# order). Cycles are the table's values x 10^4. Cluster work: see docs/cluster.md,
# "Running the paper's sweep".
scene: paper
sweep:
  first_seed: 1
  runs:
    "0": [60000]
    "1e-8": [60000]
    "1e-7": [60000]
    "1e-6": [60000]
    "1e-5": [60000]
    "0.0001": [60000]
    "0.001": [60000, 60000]
    "0.002": [180000, 300000]
    "0.003": [60000, 120000]
    "0.005": [160000, 240000]
    "0.008": [60000]
    "0.01": [140000, 480000]
    "0.012": [300000]
    "0.013": [360000, 840000]
    "0.014": [240000, 600000]
    "0.015": [660000, 720000]
    "0.016": [240000, 300000]
    "0.018": [180000]
    "0.02": [20000, 120000, 180000, 540000]
    "0.03": [20000]
    "0.05": [20000]
    "0.07": [20000, 60000]
    "0.1": [60000, 60000]
    "0.12": [60000]
    "0.14": [60000]
    "0.16": [240000, 240000]
    "0.18": [180000, 240000]
    "0.2": [230000, 240000, 240000]
    "0.21": [240000, 600000]
    "0.22": [240000, 720000]
    "0.23": [480000, 900000]
    "0.24": [300000, 600000, 660000]
    "0.25": [540000]
    "0.26": [480000, 720000]
    "0.28": [120000, 480000]
    "0.3": [120000, 720000, 840000]
    "0.32": [60000]
    "0.35": [60000]
    "0.4": [60000]
    "0.5": [60000]
    "0.7": [60000]
    "1": [60000]
    "3": [60000]
    "10": [60000]
sampling:
  transient_cycles: 10000   # aging discarded before the kept frames (the paper does not say how much)
  window_cycles: 700        # the paper averages eta over 700 cycles
  window_at: end            # ... of steady state: each run's last 700 (the default)
  samples_per_cycle: 100    # "we divided the cycle into 100 equal intervals"
  keep_contact_samples: false  # 700 x 100 samples x 2e4 contacts: reduce while streaming
  keep_cycle_dumps: false   # one copy of the per-cycle data: traj.nc and cycle_contacts.nc
  cycle_forces: window      # the maps read forces at the window's first frame only
  traj_format: compressed   # netCDF-4, lossless: 0.45 of the AMBER netCDF-3's bytes
  traj_bits: 23             # float32's precision, within 1e-3 of the seed noise of every
                            # scalar (docs/cost.md): 0.30 of the netCDF-3 bytes
  traj_period: 256          # frames of every 256th cycle and the window's; the store sums
                            # what the analysis needs of the others: lossless, bit for bit
                            # (docs/long-runs.md), a 9e5-cycle run 0.47 % of its frames
execution:
  chunk_cycles: 100         # the most a killed job loses: 1.9 h of engine time on one rank
  # Eight ranks a run (about 1300 atoms each): at one rank the 9e5-cycle runs would take
  # two years of wall time, one engine job after another, and the sweep 21,347 engine
  # jobs; at eight, 107 days and 3,424 jobs of up to 66 chunks (docs/cluster.md).
  ranks: 8
  # The sweep is 4.3e5 core-hours: asked for explicitly (the workflow refuses a scene
  # estimated above max_hours of wall time on the cores it is given).
  max_hours: 1.0e+6
