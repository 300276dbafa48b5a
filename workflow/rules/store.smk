# Stage 2: the engine's text dumps of every chunk -> the netCDF files of the output
# contract. After this stage nothing knows which engine ran.


rule store_traj:
    """Stroboscopic frames at gamma = 0 of the kept cycles (AMBER convention)."""
    input:
        initial=ENGINE_DIR + "/initial_atoms.dump",
        strobe=chunk_files(".strobe.dump.gz"),
        log=ENGINE_DIR + "/log.prepare.lammps",
    output:
        RUN_DIR + "/traj.nc",
    log:
        RUN_DIR + "/logs/store_traj.log",
    benchmark:
        benchmark_path("store_traj")
    script:
        "../scripts/store_traj.py"


rule store_quarter:
    """Frames at maximal strain, a quarter cycle after each window frame."""
    input:
        quarter=window_chunk_files(".quarter.dump.gz"),
        traj=RUN_DIR + "/traj.nc",
    output:
        RUN_DIR + "/traj_quarter.nc",
    log:
        RUN_DIR + "/logs/store_quarter.log",
    benchmark:
        benchmark_path("store_quarter")
    script:
        "../scripts/store_quarter.py"


rule store_cycle_contacts:
    """The contact list at every frame of traj.nc."""
    input:
        contacts=chunk_files(".cycle_contacts.dump.gz"),
        data=ENGINE_DIR + "/scene.data",
        log=ENGINE_DIR + "/log.prepare.lammps",
    output:
        RUN_DIR + "/cycle_contacts.nc",
    log:
        RUN_DIR + "/logs/store_cycle_contacts.log",
    benchmark:
        benchmark_path("store_cycle_contacts")
    script:
        "../scripts/store_cycle_contacts.py"


rule store_contacts:
    """The intra-cycle contact samples of the measurement window (scenes that keep them)."""
    input:
        samples=window_chunk_files(".samples.dump"),
        data=ENGINE_DIR + "/scene.data",
        log=ENGINE_DIR + "/log.prepare.lammps",
    output:
        RUN_DIR + "/contacts.nc",
    log:
        RUN_DIR + "/logs/store_contacts.log",
    benchmark:
        benchmark_path("store_contacts")
    script:
        "../scripts/store_contacts.py"
