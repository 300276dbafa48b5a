"""The atom types every engine template, every dump and the store agree on
(templates/*/ refer to them by number): the two mobile species and the three walls."""

SMALL, BIG, BOTTOM, TOP, SIDE = 1, 2, 3, 4, 5
WALL_TYPES = (BOTTOM, TOP, SIDE)
# Their names, as the store's files spell them (the CF flag_meanings of ``type``).
ATOM_TYPE_NAMES = {SMALL: "small_disk", BIG: "big_disk", BOTTOM: "bottom_wall",
                   TOP: "top_wall", SIDE: "side_wall"}
