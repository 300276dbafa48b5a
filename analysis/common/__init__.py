"""What the stages share, below all of them: it imports no stage.

- ``declarations``: the ``Quantity`` declarations every stage's ``outputs.py`` uses;
- ``statistics``: bootstrap intervals, slopes, crossing times (dynamics and report);
- ``atomic`` and ``digests``: the one atomic writer and the files' digests;
- ``dumps``: the engines' text dumps and the contact-record format, which the engine
  adapters write and merge and the store reads;
- ``atom_types``: the atom types of the templates, the dumps and the store;
- ``contact_states``: a contact's state and the Coulomb-edge rule (the constraints
  stage and the LIGGGHTS adapter's rebuild);
- ``packing``: the bulk packing fraction (constraints and dynamics);
- ``engine_cost``: the declarations of the engine's cost of a run.
"""
