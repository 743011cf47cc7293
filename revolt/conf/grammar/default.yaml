# The default scene grammar of the `prochouse` simulator (documented in docs/grammar.md).
# Statistics are meant to be plausible for real single-floor homes (Matterport3D region names,
# the 21 ObjectNav target categories plus distractors); the relation priors learn from them.
# Object rules of a region are placed in the order written: supports (bed, table, counter,
# sofa, desk) before the objects that go `on_top` of or `near` them.
name: default  # stable grammar name stored in every generated house
version: 1  # grammar format version

house:
  n_rooms: [4, 12]  # rooms per house when generate_house gets no n_rooms
  area_m2: [40.0, 400.0]  # footprint area range; room areas are rescaled into it
  aspect: [1.0, 1.8]  # footprint long side / short side
  wall_height_m: 2.6  # height of every wall
  wall_thickness_m: 0.1  # walls are centred on the room boundaries
  door_width_m: [0.8, 1.0]  # width of a door gap
  door_margin_m: 0.15  # minimum wall left between a door gap and a room corner
  extra_door_p: 0.35  # chance of a door beyond the spanning tree, scaled by neighbour weight / max weight
  door_clearance_m: 0.9  # depth of the object-free zone in front of each door, both sides
  corridor_m: 0.6  # free width kept between floor obstacles (and walls) for the robot
  min_free_fraction: 0.25  # share of a room's open floor (cells >= corridor_m/2 from walls) left reachable from its doors
  snap_m: 0.05  # room corners and cuts lie on this grid
  max_tries: 40  # layout attempts before the best one found is used

# Labels every house has, one room each at least (in this priority order when a house has fewer
# rooms than this list); on top of the labels' count minima.
required: [living room, kitchen, bedroom, bathroom]

# Non-target categories the regions may use (the ObjectNav 21 are always allowed).
distractors: [lamp, shelf, desk, refrigerator, stove, washing_machine, dryer, wardrobe, nightstand,
              coffee_table, bookshelf, rug, mirror, tv_stand, microwave, printer, laundry_basket,
              coat_rack, trash_can, speaker, dishwasher, piano, toy_box]

# Neighbour weights: how much two labels like to share a door (symmetric: the larger of the two
# declarations counts; a pair declared nowhere has weight 0 and gets a door only as a last resort).
neighbours:
  hallway: {bedroom: 5, bathroom: 4, toilet: 3, closet: 2, office: 3, laundry room: 2, living room: 3,
            kitchen: 2, dining room: 1.5, family room: 2, tv room: 2, entryway: 4, gym: 2, hallway: 1}
  kitchen: {dining room: 6, living room: 3, family room: 2.5, laundry room: 2, entryway: 1, tv room: 0.5}
  dining room: {living room: 5, family room: 2, entryway: 1.5, tv room: 0.5}
  living room: {entryway: 4, family room: 2, tv room: 2.5, office: 1, toilet: 1, gym: 0.5, bedroom: 0.5}
  bedroom: {bathroom: 3, closet: 4, office: 0.5, bedroom: 0.3, tv room: 0.3}
  bathroom: {closet: 0.5, laundry room: 0.5}
  toilet: {entryway: 1.5, laundry room: 0.5}
  closet: {entryway: 1, office: 0.3}
  office: {family room: 0.5}
  laundry room: {entryway: 0.5, closet: 0.3}
  entryway: {family room: 1, dining room: 1.5}
  family room: {tv room: 1, gym: 1.5}
  gym: {laundry room: 0.3}

# Region labels. area_m2: room area range; count: [min, max] rooms of the label per house;
# weight: relative frequency of the label when extra rooms are drawn; min_side_m / max_aspect:
# room shape limits; max_doors: at most that many doors; min_free_fraction: overrides the house's
# value for the label; connector: the label is laid out as a
# corridor strip (width_m) that the other rooms open onto (hallway).
# objects: category -> {p: probability that the room has it, count: [min, max] when it does,
#   placement: wall | corner | middle | wall_mounted | on_top | near, size: [[w], [d], [h]] box
#   ranges in metres (w along the wall, d away from it, h up), height_m: bottom height range
#   (wall_mounted), support: categories in the same room it stands on (on_top) or beside (near),
#   gap_m: distance range to the support (near)}. For on_top / near, p is conditional on a
#   support being in the room (no support: no object).
regions:
  living room:
    area_m2: [16, 32]
    count: [0, 1]
    weight: 0
    min_side_m: 3.2
    max_aspect: 2.2
    objects:
      sofa: {p: 0.95, count: [1, 2], placement: wall, size: [[1.8, 2.6], [0.85, 1.0], [0.8, 0.95]]}
      fireplace: {p: 0.35, count: [1, 1], placement: wall, size: [[1.2, 1.8], [0.4, 0.6], [1.0, 1.3]]}
      tv_stand: {p: 0.5, count: [1, 1], placement: wall, size: [[1.2, 1.8], [0.4, 0.5], [0.45, 0.6]]}
      tv_monitor: {p: 0.65, count: [1, 1], placement: wall_mounted, height_m: [1.0, 1.3], size: [[0.9, 1.4], [0.06, 0.12], [0.55, 0.8]]}
      coffee_table: {p: 0.8, count: [1, 1], placement: middle, size: [[0.9, 1.3], [0.5, 0.7], [0.4, 0.48]]}
      chair: {p: 0.55, count: [1, 3], placement: middle, size: [[0.6, 0.8], [0.6, 0.8], [0.8, 1.0]]}
      seating: {p: 0.35, count: [1, 2], placement: middle, size: [[0.5, 0.8], [0.5, 0.8], [0.4, 0.5]]}
      cushion: {p: 0.9, count: [2, 5], placement: on_top, support: [sofa, seating, chair], size: [[0.35, 0.5], [0.12, 0.2], [0.35, 0.5]]}
      table: {p: 0.3, count: [1, 1], placement: corner, size: [[0.5, 0.7], [0.5, 0.7], [0.5, 0.7]]}
      cabinet: {p: 0.35, count: [1, 2], placement: wall, size: [[0.8, 1.6], [0.4, 0.5], [0.7, 1.2]]}
      bookshelf: {p: 0.35, count: [1, 2], placement: wall, size: [[0.8, 1.2], [0.3, 0.4], [1.6, 2.0]]}
      piano: {p: 0.06, count: [1, 1], placement: wall, size: [[1.4, 1.6], [0.55, 0.65], [1.1, 1.3]]}
      lamp: {p: 0.6, count: [1, 2], placement: corner, size: [[0.3, 0.45], [0.3, 0.45], [1.4, 1.7]]}
      plant: {p: 0.6, count: [1, 3], placement: corner, size: [[0.35, 0.6], [0.35, 0.6], [0.6, 1.6]]}
      picture: {p: 0.85, count: [1, 4], placement: wall_mounted, height_m: [1.1, 1.6], size: [[0.4, 1.2], [0.03, 0.06], [0.3, 0.9]]}
      stool: {p: 0.08, count: [1, 1], placement: middle, size: [[0.35, 0.45], [0.35, 0.45], [0.45, 0.65]]}
      gym_equipment: {p: 0.03, count: [1, 1], placement: wall, size: [[0.6, 0.9], [1.2, 1.8], [0.5, 1.4]]}
      rug: {p: 0.5, count: [1, 1], placement: middle, size: [[1.4, 2.4], [1.0, 1.8], [0.01, 0.02]]}

  family room:
    area_m2: [14, 28]
    count: [0, 1]
    weight: 0.8
    min_side_m: 3.0
    max_aspect: 2.2
    objects:
      sofa: {p: 0.85, count: [1, 2], placement: wall, size: [[1.8, 2.6], [0.85, 1.0], [0.8, 0.95]]}
      tv_stand: {p: 0.4, count: [1, 1], placement: wall, size: [[1.2, 1.8], [0.4, 0.5], [0.45, 0.6]]}
      tv_monitor: {p: 0.55, count: [1, 1], placement: wall_mounted, height_m: [1.0, 1.3], size: [[0.9, 1.4], [0.06, 0.12], [0.55, 0.8]]}
      fireplace: {p: 0.25, count: [1, 1], placement: wall, size: [[1.2, 1.8], [0.4, 0.6], [1.0, 1.3]]}
      table: {p: 0.45, count: [1, 1], placement: middle, size: [[0.9, 1.6], [0.7, 1.0], [0.7, 0.78]]}
      chair: {p: 0.9, count: [1, 4], placement: near, support: [table], gap_m: [0.02, 0.15], size: [[0.42, 0.5], [0.42, 0.5], [0.8, 1.0]]}
      seating: {p: 0.4, count: [1, 2], placement: middle, size: [[0.5, 0.8], [0.5, 0.8], [0.4, 0.5]]}
      cushion: {p: 0.8, count: [2, 5], placement: on_top, support: [sofa, seating], size: [[0.35, 0.5], [0.12, 0.2], [0.35, 0.5]]}
      gym_equipment: {p: 0.2, count: [1, 2], placement: wall, size: [[0.6, 0.9], [1.2, 1.8], [0.5, 1.4]]}
      shelf: {p: 0.3, count: [1, 2], placement: wall, size: [[0.8, 1.4], [0.3, 0.4], [1.2, 2.0]]}
      toy_box: {p: 0.2, count: [1, 1], placement: wall, size: [[0.6, 0.9], [0.4, 0.5], [0.4, 0.5]]}
      picture: {p: 0.6, count: [1, 3], placement: wall_mounted, height_m: [1.1, 1.6], size: [[0.4, 1.2], [0.03, 0.06], [0.3, 0.9]]}
      plant: {p: 0.4, count: [1, 2], placement: corner, size: [[0.35, 0.6], [0.35, 0.6], [0.6, 1.6]]}
      lamp: {p: 0.4, count: [1, 1], placement: corner, size: [[0.3, 0.45], [0.3, 0.45], [1.4, 1.7]]}
      rug: {p: 0.35, count: [1, 1], placement: middle, size: [[1.4, 2.4], [1.0, 1.8], [0.01, 0.02]]}

  tv room:
    area_m2: [10, 20]
    count: [0, 1]
    weight: 0.5
    min_side_m: 2.8
    max_aspect: 2.0
    objects:
      sofa: {p: 0.85, count: [1, 2], placement: wall, size: [[1.8, 2.6], [0.85, 1.0], [0.8, 0.95]]}
      tv_stand: {p: 0.6, count: [1, 1], placement: wall, size: [[1.2, 1.8], [0.4, 0.5], [0.45, 0.6]]}
      tv_monitor: {p: 0.97, count: [1, 1], placement: wall_mounted, height_m: [1.0, 1.3], size: [[1.0, 1.6], [0.06, 0.12], [0.6, 0.9]]}
      speaker: {p: 0.4, count: [1, 2], placement: corner, size: [[0.25, 0.35], [0.25, 0.35], [0.8, 1.1]]}
      coffee_table: {p: 0.5, count: [1, 1], placement: middle, size: [[0.9, 1.3], [0.5, 0.7], [0.4, 0.48]]}
      seating: {p: 0.5, count: [1, 2], placement: middle, size: [[0.6, 0.9], [0.6, 0.9], [0.8, 1.0]]}
      cushion: {p: 0.7, count: [1, 4], placement: on_top, support: [sofa, seating], size: [[0.35, 0.5], [0.12, 0.2], [0.35, 0.5]]}
      chair: {p: 0.3, count: [1, 2], placement: middle, size: [[0.6, 0.8], [0.6, 0.8], [0.8, 1.0]]}
      table: {p: 0.2, count: [1, 1], placement: corner, size: [[0.5, 0.7], [0.5, 0.7], [0.5, 0.7]]}
      cabinet: {p: 0.3, count: [1, 1], placement: wall, size: [[0.8, 1.4], [0.4, 0.5], [0.6, 1.0]]}
      picture: {p: 0.4, count: [1, 2], placement: wall_mounted, height_m: [1.1, 1.6], size: [[0.4, 1.0], [0.03, 0.06], [0.3, 0.8]]}
      plant: {p: 0.2, count: [1, 1], placement: corner, size: [[0.35, 0.6], [0.35, 0.6], [0.6, 1.4]]}

  kitchen:
    area_m2: [8, 18]
    count: [0, 1]
    weight: 0
    min_side_m: 2.4
    max_aspect: 2.5
    min_free_fraction: 0.2
    objects:
      refrigerator: {p: 0.95, count: [1, 1], placement: wall, size: [[0.6, 0.9], [0.65, 0.75], [1.7, 1.9]]}
      stove: {p: 0.9, count: [1, 1], placement: wall, size: [[0.6, 0.9], [0.6, 0.65], [0.88, 0.92]]}
      counter: {p: 0.98, count: [1, 3], placement: wall, size: [[1.2, 3.0], [0.6, 0.65], [0.88, 0.92]]}
      dishwasher: {p: 0.4, count: [1, 1], placement: wall, size: [[0.6, 0.6], [0.6, 0.62], [0.85, 0.88]]}
      sink: {p: 0.92, count: [1, 1], placement: on_top, support: [counter], size: [[0.5, 0.8], [0.4, 0.5], [0.15, 0.25]]}
      microwave: {p: 0.5, count: [1, 1], placement: on_top, support: [counter], size: [[0.45, 0.55], [0.35, 0.4], [0.28, 0.32]]}
      cabinet: {p: 0.85, count: [1, 3], placement: wall_mounted, height_m: [1.4, 1.6], size: [[0.6, 1.2], [0.3, 0.35], [0.6, 0.8]]}
      table: {p: 0.35, count: [1, 1], placement: middle, size: [[0.8, 1.2], [0.7, 0.9], [0.72, 0.78]]}
      chair: {p: 0.9, count: [1, 4], placement: near, support: [table], gap_m: [0.02, 0.15], size: [[0.42, 0.5], [0.42, 0.5], [0.8, 1.0]]}
      stool: {p: 0.45, count: [1, 4], placement: near, support: [counter], gap_m: [0.02, 0.1], size: [[0.35, 0.42], [0.35, 0.42], [0.6, 0.8]]}
      towel: {p: 0.2, count: [1, 1], placement: wall_mounted, height_m: [0.8, 1.0], size: [[0.3, 0.5], [0.04, 0.08], [0.4, 0.6]]}
      plant: {p: 0.2, count: [1, 1], placement: on_top, support: [counter, table], size: [[0.15, 0.3], [0.15, 0.3], [0.2, 0.4]]}
      picture: {p: 0.25, count: [1, 1], placement: wall_mounted, height_m: [1.2, 1.6], size: [[0.3, 0.6], [0.03, 0.05], [0.3, 0.5]]}
      trash_can: {p: 0.5, count: [1, 1], placement: corner, size: [[0.3, 0.4], [0.3, 0.4], [0.5, 0.7]]}
      tv_monitor: {p: 0.08, count: [1, 1], placement: on_top, support: [counter], size: [[0.4, 0.6], [0.06, 0.1], [0.3, 0.4]]}

  dining room:
    area_m2: [9, 18]
    count: [0, 1]
    weight: 3
    min_side_m: 2.8
    max_aspect: 2.0
    objects:
      table: {p: 0.97, count: [1, 1], placement: middle, size: [[1.2, 2.2], [0.8, 1.1], [0.72, 0.78]]}
      chair: {p: 0.97, count: [4, 8], placement: near, support: [table], gap_m: [0.02, 0.12], size: [[0.42, 0.5], [0.42, 0.5], [0.85, 1.0]]}
      cabinet: {p: 0.5, count: [1, 1], placement: wall, size: [[1.2, 1.8], [0.4, 0.5], [0.8, 0.95]]}
      counter: {p: 0.1, count: [1, 1], placement: wall, size: [[1.2, 2.0], [0.5, 0.6], [0.9, 1.05]]}
      picture: {p: 0.75, count: [1, 3], placement: wall_mounted, height_m: [1.2, 1.6], size: [[0.4, 1.2], [0.03, 0.06], [0.3, 0.9]]}
      plant: {p: 0.4, count: [1, 2], placement: corner, size: [[0.35, 0.6], [0.35, 0.6], [0.6, 1.6]]}
      lamp: {p: 0.2, count: [1, 1], placement: corner, size: [[0.3, 0.45], [0.3, 0.45], [1.4, 1.7]]}
      shelf: {p: 0.2, count: [1, 1], placement: wall, size: [[0.8, 1.2], [0.35, 0.45], [1.6, 2.0]]}
      fireplace: {p: 0.08, count: [1, 1], placement: wall, size: [[1.2, 1.8], [0.4, 0.6], [1.0, 1.3]]}
      seating: {p: 0.1, count: [1, 1], placement: wall, size: [[1.0, 1.6], [0.4, 0.5], [0.45, 0.5]]}
      rug: {p: 0.3, count: [1, 1], placement: middle, size: [[1.4, 2.0], [1.0, 1.6], [0.01, 0.02]]}

  bedroom:
    area_m2: [9, 20]
    count: [0, 6]
    weight: 5
    min_side_m: 2.7
    max_aspect: 2.0
    objects:
      bed: {p: 0.98, count: [1, 1], placement: wall, size: [[0.9, 1.8], [1.95, 2.1], [0.45, 0.6]]}
      nightstand: {p: 0.8, count: [1, 2], placement: near, support: [bed], gap_m: [0.02, 0.1], size: [[0.4, 0.55], [0.35, 0.45], [0.5, 0.65]]}
      lamp: {p: 0.5, count: [1, 2], placement: on_top, support: [nightstand, desk], size: [[0.2, 0.3], [0.2, 0.3], [0.35, 0.55]]}
      cushion: {p: 0.7, count: [1, 3], placement: on_top, support: [bed], size: [[0.4, 0.6], [0.3, 0.4], [0.12, 0.2]]}
      chest_of_drawers: {p: 0.7, count: [1, 1], placement: wall, size: [[0.8, 1.4], [0.45, 0.55], [0.8, 1.2]]}
      wardrobe: {p: 0.5, count: [1, 2], placement: wall, size: [[1.0, 2.0], [0.55, 0.65], [1.9, 2.2]]}
      clothes: {p: 0.45, count: [1, 3], placement: on_top, support: [bed, chair, chest_of_drawers], size: [[0.3, 0.5], [0.3, 0.5], [0.05, 0.15]]}
      picture: {p: 0.7, count: [1, 3], placement: wall_mounted, height_m: [1.1, 1.6], size: [[0.4, 1.0], [0.03, 0.06], [0.3, 0.8]]}
      desk: {p: 0.2, count: [1, 1], placement: wall, size: [[1.0, 1.4], [0.55, 0.7], [0.72, 0.76]]}
      chair: {p: 0.9, count: [1, 1], placement: near, support: [desk], gap_m: [0.02, 0.15], size: [[0.45, 0.55], [0.45, 0.55], [0.8, 1.0]]}
      tv_monitor: {p: 0.25, count: [1, 1], placement: wall_mounted, height_m: [1.0, 1.4], size: [[0.8, 1.2], [0.06, 0.1], [0.5, 0.7]]}
      cabinet: {p: 0.2, count: [1, 1], placement: wall, size: [[0.6, 1.0], [0.4, 0.5], [0.6, 1.0]]}
      mirror: {p: 0.3, count: [1, 1], placement: wall_mounted, height_m: [0.9, 1.2], size: [[0.4, 0.8], [0.03, 0.05], [0.8, 1.2]]}
      seating: {p: 0.1, count: [1, 1], placement: near, support: [bed], gap_m: [0.05, 0.2], size: [[0.8, 1.2], [0.4, 0.5], [0.4, 0.5]]}
      plant: {p: 0.2, count: [1, 1], placement: corner, size: [[0.3, 0.5], [0.3, 0.5], [0.5, 1.2]]}
      rug: {p: 0.3, count: [1, 1], placement: middle, size: [[1.2, 2.0], [0.8, 1.4], [0.01, 0.02]]}

  bathroom:
    area_m2: [4.2, 10]
    count: [0, 4]
    weight: 3
    min_side_m: 1.7
    max_aspect: 2.2
    max_doors: 2
    min_free_fraction: 0.1
    objects:
      toilet: {p: 0.97, count: [1, 1], placement: wall, size: [[0.38, 0.45], [0.65, 0.75], [0.75, 0.85]]}
      sink: {p: 0.95, count: [1, 2], placement: wall, size: [[0.5, 1.0], [0.45, 0.55], [0.8, 0.9]]}
      shower: {p: 0.6, count: [1, 1], placement: corner, size: [[0.8, 1.0], [0.8, 1.0], [1.9, 2.1]]}
      bathtub: {p: 0.55, count: [1, 1], placement: wall, size: [[1.5, 1.7], [0.7, 0.8], [0.5, 0.6]]}
      towel: {p: 0.85, count: [1, 3], placement: wall_mounted, height_m: [0.9, 1.3], size: [[0.4, 0.7], [0.05, 0.1], [0.5, 0.8]]}
      mirror: {p: 0.6, count: [1, 1], placement: wall_mounted, height_m: [1.2, 1.4], size: [[0.5, 0.9], [0.03, 0.05], [0.6, 0.9]]}
      cabinet: {p: 0.4, count: [1, 1], placement: wall_mounted, height_m: [1.3, 1.5], size: [[0.4, 0.7], [0.15, 0.25], [0.5, 0.7]]}
      picture: {p: 0.25, count: [1, 1], placement: wall_mounted, height_m: [1.3, 1.6], size: [[0.3, 0.5], [0.03, 0.05], [0.3, 0.5]]}
      plant: {p: 0.15, count: [1, 1], placement: corner, size: [[0.25, 0.4], [0.25, 0.4], [0.4, 0.9]]}
      trash_can: {p: 0.4, count: [1, 1], placement: corner, size: [[0.2, 0.3], [0.2, 0.3], [0.3, 0.4]]}
      laundry_basket: {p: 0.15, count: [1, 1], placement: corner, size: [[0.4, 0.5], [0.3, 0.4], [0.5, 0.6]]}

  toilet:
    area_m2: [1.6, 4]
    count: [0, 2]
    weight: 1
    min_side_m: 1.1
    max_aspect: 2.5
    max_doors: 1
    min_free_fraction: 0.0
    objects:
      toilet: {p: 0.99, count: [1, 1], placement: wall, size: [[0.38, 0.45], [0.65, 0.72], [0.75, 0.85]]}
      sink: {p: 0.8, count: [1, 1], placement: wall, size: [[0.35, 0.5], [0.3, 0.4], [0.8, 0.9]]}
      towel: {p: 0.6, count: [1, 1], placement: wall_mounted, height_m: [0.9, 1.2], size: [[0.3, 0.5], [0.05, 0.08], [0.4, 0.6]]}
      mirror: {p: 0.4, count: [1, 1], placement: wall_mounted, height_m: [1.2, 1.4], size: [[0.3, 0.6], [0.03, 0.05], [0.5, 0.7]]}
      picture: {p: 0.2, count: [1, 1], placement: wall_mounted, height_m: [1.3, 1.6], size: [[0.25, 0.4], [0.03, 0.05], [0.25, 0.4]]}
      plant: {p: 0.1, count: [1, 1], placement: corner, size: [[0.2, 0.3], [0.2, 0.3], [0.3, 0.6]]}

  closet:
    area_m2: [1.6, 5]
    count: [0, 4]
    weight: 1.5
    min_side_m: 1.2
    max_aspect: 3.0
    max_doors: 1
    min_free_fraction: 0.1
    objects:
      clothes: {p: 0.85, count: [1, 3], placement: wall_mounted, height_m: [0.6, 0.9], size: [[0.6, 1.4], [0.45, 0.55], [0.9, 1.2]]}
      shelf: {p: 0.6, count: [1, 2], placement: wall, size: [[0.6, 1.2], [0.3, 0.45], [1.6, 2.1]]}
      cabinet: {p: 0.3, count: [1, 1], placement: wall, size: [[0.5, 0.9], [0.4, 0.5], [0.8, 1.2]]}
      chest_of_drawers: {p: 0.2, count: [1, 1], placement: wall, size: [[0.6, 1.0], [0.4, 0.5], [0.8, 1.1]]}
      towel: {p: 0.15, count: [1, 2], placement: on_top, support: [shelf, cabinet], size: [[0.3, 0.4], [0.25, 0.3], [0.08, 0.15]]}
      laundry_basket: {p: 0.2, count: [1, 1], placement: corner, size: [[0.4, 0.5], [0.3, 0.4], [0.5, 0.6]]}

  hallway:
    area_m2: [4, 30]
    count: [0, 2]
    weight: 0
    min_side_m: 1.1
    max_aspect: 20.0
    connector: true
    width_m: [1.2, 1.6]
    connector_min_rooms: 5
    rooms_per_connector: 9
    connector_p: 0.9
    objects:
      picture: {p: 0.6, count: [1, 3], placement: wall_mounted, height_m: [1.2, 1.6], size: [[0.3, 0.9], [0.03, 0.05], [0.3, 0.7]]}
      cabinet: {p: 0.25, count: [1, 1], placement: wall, size: [[0.6, 1.2], [0.3, 0.38], [0.8, 1.0]]}
      table: {p: 0.15, count: [1, 1], placement: wall, size: [[0.8, 1.2], [0.3, 0.38], [0.75, 0.85]]}
      plant: {p: 0.2, count: [1, 1], placement: corner, size: [[0.3, 0.45], [0.3, 0.45], [0.6, 1.4]]}
      seating: {p: 0.1, count: [1, 1], placement: wall, size: [[0.8, 1.2], [0.3, 0.38], [0.42, 0.48]]}
      chest_of_drawers: {p: 0.08, count: [1, 1], placement: wall, size: [[0.6, 1.0], [0.3, 0.38], [0.8, 1.0]]}
      mirror: {p: 0.15, count: [1, 1], placement: wall_mounted, height_m: [0.9, 1.2], size: [[0.4, 0.7], [0.03, 0.05], [0.8, 1.1]]}
      rug: {p: 0.2, count: [1, 1], placement: middle, size: [[0.6, 0.8], [1.2, 2.4], [0.01, 0.02]]}

  entryway:
    area_m2: [3, 8]
    count: [0, 1]
    weight: 1.2
    min_side_m: 1.5
    max_aspect: 2.5
    objects:
      seating: {p: 0.35, count: [1, 1], placement: wall, size: [[0.8, 1.2], [0.35, 0.45], [0.42, 0.48]]}
      cabinet: {p: 0.4, count: [1, 1], placement: wall, size: [[0.6, 1.2], [0.3, 0.4], [0.8, 1.1]]}
      coat_rack: {p: 0.4, count: [1, 1], placement: corner, size: [[0.4, 0.5], [0.4, 0.5], [1.7, 1.9]]}
      table: {p: 0.2, count: [1, 1], placement: wall, size: [[0.8, 1.2], [0.3, 0.4], [0.75, 0.85]]}
      chest_of_drawers: {p: 0.15, count: [1, 1], placement: wall, size: [[0.6, 1.0], [0.35, 0.45], [0.8, 1.0]]}
      picture: {p: 0.4, count: [1, 2], placement: wall_mounted, height_m: [1.2, 1.6], size: [[0.3, 0.8], [0.03, 0.05], [0.3, 0.6]]}
      mirror: {p: 0.4, count: [1, 1], placement: wall_mounted, height_m: [0.9, 1.2], size: [[0.4, 0.7], [0.03, 0.05], [0.8, 1.1]]}
      plant: {p: 0.3, count: [1, 1], placement: corner, size: [[0.3, 0.5], [0.3, 0.5], [0.6, 1.4]]}
      rug: {p: 0.3, count: [1, 1], placement: middle, size: [[0.6, 1.0], [0.8, 1.4], [0.01, 0.02]]}

  office:
    area_m2: [7, 14]
    count: [0, 2]
    weight: 1.2
    min_side_m: 2.4
    max_aspect: 2.0
    objects:
      desk: {p: 0.95, count: [1, 2], placement: wall, size: [[1.0, 1.6], [0.6, 0.8], [0.72, 0.76]]}
      chair: {p: 0.95, count: [1, 2], placement: near, support: [desk], gap_m: [0.02, 0.15], size: [[0.5, 0.6], [0.5, 0.6], [0.9, 1.1]]}
      tv_monitor: {p: 0.55, count: [1, 2], placement: on_top, support: [desk], size: [[0.5, 0.7], [0.15, 0.22], [0.35, 0.5]]}
      printer: {p: 0.2, count: [1, 1], placement: on_top, support: [desk, cabinet], size: [[0.4, 0.5], [0.35, 0.45], [0.2, 0.3]]}
      bookshelf: {p: 0.6, count: [1, 2], placement: wall, size: [[0.8, 1.2], [0.3, 0.4], [1.6, 2.0]]}
      cabinet: {p: 0.5, count: [1, 2], placement: wall, size: [[0.4, 0.9], [0.45, 0.6], [0.7, 1.3]]}
      shelf: {p: 0.3, count: [1, 1], placement: wall_mounted, height_m: [1.3, 1.6], size: [[0.6, 1.2], [0.2, 0.3], [0.03, 0.05]]}
      picture: {p: 0.5, count: [1, 2], placement: wall_mounted, height_m: [1.2, 1.6], size: [[0.3, 0.8], [0.03, 0.05], [0.3, 0.6]]}
      plant: {p: 0.35, count: [1, 1], placement: corner, size: [[0.3, 0.5], [0.3, 0.5], [0.5, 1.4]]}
      lamp: {p: 0.4, count: [1, 1], placement: corner, size: [[0.3, 0.4], [0.3, 0.4], [1.4, 1.7]]}
      seating: {p: 0.15, count: [1, 1], placement: middle, size: [[0.6, 0.8], [0.6, 0.8], [0.8, 1.0]]}
      sofa: {p: 0.1, count: [1, 1], placement: wall, size: [[1.4, 2.0], [0.8, 0.9], [0.8, 0.9]]}
      trash_can: {p: 0.3, count: [1, 1], placement: corner, size: [[0.25, 0.35], [0.25, 0.35], [0.3, 0.45]]}

  laundry room:
    area_m2: [3.5, 8]
    count: [0, 1]
    weight: 0.9
    min_side_m: 1.7
    max_aspect: 2.5
    min_free_fraction: 0.1
    objects:
      washing_machine: {p: 0.95, count: [1, 1], placement: wall, size: [[0.6, 0.62], [0.6, 0.65], [0.85, 0.9]]}
      dryer: {p: 0.7, count: [1, 1], placement: wall, size: [[0.6, 0.62], [0.6, 0.65], [0.85, 0.9]]}
      counter: {p: 0.35, count: [1, 1], placement: wall, size: [[0.8, 1.6], [0.55, 0.65], [0.88, 0.92]]}
      sink: {p: 0.5, count: [1, 1], placement: wall, size: [[0.5, 0.7], [0.45, 0.55], [0.8, 0.9]]}
      cabinet: {p: 0.6, count: [1, 2], placement: wall_mounted, height_m: [1.4, 1.6], size: [[0.6, 1.0], [0.3, 0.35], [0.6, 0.8]]}
      shelf: {p: 0.4, count: [1, 1], placement: wall, size: [[0.6, 1.0], [0.3, 0.4], [1.6, 2.0]]}
      towel: {p: 0.5, count: [1, 2], placement: on_top, support: [washing_machine, dryer, counter], size: [[0.3, 0.4], [0.25, 0.35], [0.06, 0.12]]}
      clothes: {p: 0.6, count: [1, 2], placement: on_top, support: [washing_machine, dryer, counter], size: [[0.3, 0.45], [0.3, 0.4], [0.08, 0.2]]}
      laundry_basket: {p: 0.5, count: [1, 2], placement: corner, size: [[0.4, 0.5], [0.3, 0.4], [0.5, 0.6]]}

  gym:
    area_m2: [9, 20]
    count: [0, 1]
    weight: 0.5
    min_side_m: 2.8
    max_aspect: 2.2
    objects:
      gym_equipment: {p: 0.97, count: [1, 4], placement: wall, size: [[0.6, 1.0], [1.2, 2.0], [0.5, 1.5]]}
      mirror: {p: 0.5, count: [1, 2], placement: wall_mounted, height_m: [0.4, 0.6], size: [[0.8, 1.6], [0.03, 0.05], [1.4, 1.8]]}
      tv_monitor: {p: 0.3, count: [1, 1], placement: wall_mounted, height_m: [1.3, 1.6], size: [[0.8, 1.2], [0.06, 0.1], [0.5, 0.7]]}
      towel: {p: 0.4, count: [1, 2], placement: wall_mounted, height_m: [0.9, 1.3], size: [[0.3, 0.5], [0.04, 0.08], [0.4, 0.6]]}
      seating: {p: 0.2, count: [1, 1], placement: wall, size: [[1.0, 1.4], [0.35, 0.45], [0.42, 0.48]]}
      shelf: {p: 0.3, count: [1, 1], placement: wall, size: [[0.6, 1.0], [0.3, 0.4], [1.0, 1.6]]}
      plant: {p: 0.1, count: [1, 1], placement: corner, size: [[0.3, 0.5], [0.3, 0.5], [0.6, 1.4]]}
      rug: {p: 0.4, count: [1, 1], placement: middle, size: [[1.0, 1.8], [0.6, 1.0], [0.01, 0.02]]}
