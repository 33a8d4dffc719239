# A small ROS map (map_server YAML and PGM) of an 8 x 5 m L-shaped hall with a
# table, two pillars, a shelf and a sofa, drawn for ccpp-tui's examples.
# Licence: MIT, as ccpp-tui (pyproject.toml); hall.pgm is under the same licence.
image: hall.pgm
resolution: 0.05
origin: [0.0, 0.0, 0.0]
occupied_thresh: 0.65
free_thresh: 0.25
negate: 0
mode: trinary
