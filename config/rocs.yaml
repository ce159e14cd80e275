# RoCS configuration. Every command that reads configuration takes --config FILE.

knowledge:
  # The defaults reproduce the published RoCS knowledge base: k = 4 for every property,
  # per-instance means over repetitions, values as measured (no scaling).
  seed: 0
  k_default: 4
  k: {}              # per-property override, e.g. {size: 5}
  aggregation: mean  # mean | median over an instance's repetitions
  scaling: none      # none | standard | minmax, per dimension, before k-means
  n_init: 100        # k-means restarts; the lowest-inertia partition wins
  method: auto       # auto: exact optimum for 1-D properties, k-means for the rest | kmeans: k-means for all
  restart_sample: 20000  # above this many instances, restarts run on a seeded sample, then one refinement on all

extraction:
  # The paper's parameters (section 2).
  voxel_leaf: 0.0025         # m
  ransac_iterations: 10000
  ransac_threshold: 0.02     # m
  normal_agreement: 0.95     # flatness is 0 below this share of agreeing normals
  hollowness_min_depth: 0.01 # m; hollowness is 0 when h - b is below it
  seed: 0

export:
  base_iri: "https://rocs.example.org/kb#"

substitution:
  # A functional property says what an object is for, a physical one only what it is
  # like: functional agreement counts twice, and what the task needs counts twice again.
  physical_weight: 1
  functional_weight: 2
  task_weight: 4
  # Decline when the best candidate reaches less than this fraction of the missing
  # tool's similarity with itself.
  adequacy: 0.5
  tasks:
    serve: {needs: [support]}
    carry_liquid: {needs: [containment]}
    push: {needs: [movability]}
    stop: {needs: [blockage]}

# The task vocabulary (RoCS extension): what a substitute must have (requires: hard bounds on
# a property, in its units: capacity in ml, top_area in m2, cavity_depth and extent in m) and
# what counts more in its score (needs: functional properties weighted by task_weight;
# prefers: per-property weights). A class meets a requirement when at least `share` (default
# 0.5) of its instances hold a quality whose centroid does. Requirements on the absolute
# extensions (extent, top_area, cavity_depth, capacity) cannot be decided on a KB without
# them (the published dataset has none): they are reported as not evaluable there. Add your
# own tasks here; `rocs substitute RUN --task NAME`.
tasks:
  hold_liquid:
    description: contain and carry a liquid (soup, water, coffee)
    needs: [containment]
    requires:
      - {property: hollowness, at_least: 0.5}     # open and mostly hollow
      - {property: cavity_depth, at_least: 0.04}  # m: deep enough not to spill when carried
      - {property: capacity, at_least: 150}       # ml: a serving
  serve_food:
    description: carry solid food to eat from (sliced fruit, toast, cake)
    needs: [support]
    requires:
      - {property: hollowness, at_least: 0.5}     # a dish, not a board or a closed box
      - {property: top_area, at_least: 0.015}     # m2: room for a portion (a 14 cm dish)
      - {property: cavity_depth, at_least: 0.01}  # m: a rim keeps the food on
    prefers: {top_area: 2}
  carry_items:
    description: carry several items at once on a flat surface (drinks)
    needs: [support]
    requires:
      - {property: flatness, at_least: 0.5}       # a flat top to stand things on
      - {property: top_area, at_least: 0.06}      # m2: room for four cups' bases and more
    prefers: {top_area: 2}
  pack_items:
    description: enclose items to move them
    needs: [containment]
    requires:
      - {property: flatness, at_least: 0.5}       # a closed, flat top
      - {property: hollowness, at_most: 0.2}      # closed, not an open vessel
      - {property: extent, dimension: height, at_least: 0.06}  # m: room inside for more than one layer
      - {property: top_area, at_least: 0.012}     # m2
  wipe:
    description: wipe or scrub a surface (a dish sponge)
    requires:
      - {property: rigidity, at_least: 0.4}       # gives under the hand
      - {property: extent, dimension: height, at_most: 0.05}  # m: flat enough to hold under the palm

acquisition:
  catalog: config/catalog/household.yaml
  seed: 0
  workers: 1
  profiles:
    full: {instances: null, repetitions: 10}
    quick: {instances: 2, repetitions: 2}
  # The experiments (paper section 4.1); the effort limit and the ramp rate are the paper's.
  experiments:
    effort_limit: 8.0        # N m; the press stops when any joint exceeds it
    press_speed: 0.02        # m/s while pressing, after 0.6 s of free motion above the object
    ramp_rate: 0.05          # rad/s, from 0 rad
    ramp_frame_period: 0.2   # s between ramp camera frames (0.01 rad)
  # The PyBullet twin: Xtion Pro cameras (58 x 45 deg, 640 x 480) with the Kinect-family
  # axial noise model sigma(z) = a + b (z - z0)^2 and 1/8-pixel disparity quantisation.
  twin:
    timestep: 0.004166666666666667  # s (240 Hz)
    width: 640
    height: 480
    fov_vertical: 45.0
    depth_noise: {a: 0.0012, b: 0.0019, z0: 0.4, baseline: 0.075, subpixel: 8}
    placement_sigma: 0.003   # m, putting the object back between repetitions
    effort_noise: 0.08       # N m
    # N/m, the plate's facing: a stiff aluminium plate with a thin hard-rubber sheet compresses
    # ~0.02 mm at the effort limit's ~20 N, so the tool's travel is the object's deformation.
    pad_stiffness: 1000000.0

evaluation:
  # The paper's section 4: k = 2..11 for the semantics pyramid (11 = the number of classes),
  # and one substitution scenario per class with 5 randomly drawn available classes.
  seed: 0
  semantics_k: [2, 3, 4, 5, 6, 7, 8, 9, 10, 11]
  substitution_choices: 5

store:
  # Commands take a run directory (its store.sqlite) or --store URL; with neither they use
  # this URL, e.g. postgresql://rocs@db-host:5432/rocs for one store several robots share.
  # Leave the password out: libpq reads PGPASSWORD or ~/.pgpass.
  url: null

limits:
  # Bounds on work a user's input can make arbitrarily large (README, "Limits"). Not part
  # of the configuration digest: they decide whether work is done, never its numbers.
  query_seconds: 60.0        # rocs query: grounding and solving, wall seconds
  query_memory_mb: 2048      # rocs query: address space of the solver process, MiB
  max_repetition: 1000       # largest repetition number an import accepts
  max_instance_number: 100000
  max_k: 64                  # knowledge.k, knowledge.k_default, --k
  max_restarts: 1000         # knowledge.n_init
  file_max_mb: 256           # a dataset CSV or a query program
  line_max_chars: 65536      # a line of a dataset CSV
  max_mass_kg: 100.0         # heaviness above this is refused (import) or failed (extraction)
  max_extent_m: 5.0          # absolute extensions: extent and cavity depth <= this, area and capacity from it
  range_tolerance: 0.25      # normalised properties may lie in [-0.25, 1.25] (sensor noise)
