# D0, the paper's baseline design (seed §3.2, Table 3.2). Lengths in m, mass in kg, tensions in N.
# The cube family (pipeline/rig/cube.py) generates the explicit model: world origin at the centre of the ground
# face, z up; one pulley at each of the 8 frame corners; body frame at the platform CoM; the floor is z = 0.
# Attachment reading (seed summary §1; the seed's Fig. 3.1/3.3/4.1 show "cross-connected" cables but give no
# coordinates): the upper cable of the pulley at corner (sx, sy, top) attaches to the platform's bottom corner
# (sx·w/2, sy·w/2, −h/2); the lower cable of the pulley at (sx, sy, bottom) attaches to the top face on its edge,
# c = attach_offset in from the corner: (sx·(w/2 − c), sy·w/2, +h/2). With w = 2c (W1) two lower cables share
# the edge midpoint by design.
defaults:
  - cube_schema
  - _self_

name: d0
family: cube
frame:
  size: 0.45            # cube edge
platform:
  width: 0.10           # w, square top/bottom faces w × w
  height: 0.025         # h
  attach_offset: 0.025  # c, the paper's "cable attachment point", in [0, w/2]
  mass: 0.858
  # Mass model. fixed: the seed's 0.858 kg (§4.2) as the solid 0.10 × 0.10 × 0.025 m cuboid, CoM at its centre: the
  # paper's reading, which reproduces Table 3.2 (every paper design keeps it). parts: mass, CoM and inertia summed
  # from the parts below (pipeline/rig/parts.py, parallel-axis theorem); the workspace metrics report the
  # parts-based numbers beside the fixed ones either way. D0's parts (seed Table 4.3, §4.2, Fig. 4.7: "the tension
  # sensor signal amplifier, an Arduino Mega, and a wireless module are mounted underneath the platform"):
  mass_model: fixed
  deck:                 # "6061 Aluminum Plate (9057K377)", a 0.1 m cuboid 0.025 m high (seed §4.2)
    material: 6061-T6 aluminium
    density_kg_m3: 2700.0  # ASM Aerospace Specification Metals / MatWeb, Aluminum 6061-T6: 2.70 g/cm³
    thickness_m: ${..height}  # the whole block (the electronics hang below it); the variants H1, H2 inherit theirs
    overhang_m: 0.001   # how far a part may reach past the deck's edge: the 101.52 mm Arduino Mega cannot lie within
                        # D0's 100 mm square at any angle, so under D0 it overhangs 0.76 mm on each side
  hardware:             # one fitting per cable attachment point, centred on it
    name: eye screw
    mass_kg: 0.003      # ASSUMED: an M3 stainless eye screw with nut (no part named in the seed)
    size_m: [0.008, 0.008, 0.008]  # ASSUMED envelope; also the eyelet size the attachment spacing must exceed
  # Layout under the deck (a builder's, ASSUMED: the seed's Fig. 4.7 shows the parts but gives no positions), seen
  # from below, +y up: a 5 mm wiring layer on the deck's underside inside the eye screws at the bottom corners
  # (their 8 mm boxes reach 4 mm below the deck and 4 mm in from each corner); the boards on 5 mm standoffs under
  # it: the Mega along the -y half, the 9 V battery strapped under the Mega, the two HX711 stacks side by side in
  # the +y half and the radio at the +y edge between them. No two boxes intersect (pipeline/rig/parts.py refuses
  # that); the electronics reach 37.5 mm below the deck.
  parts:                # boxes; centre [x, y, z]: x, y body frame, z from the deck's bottom face (< 0: below it)
    - name: wiring and mounting screws
      mass_kg: 0.020    # ASSUMED
      size_m: [0.08, 0.08, 0.005]   # a layer: x, y in [-0.04, 0.04] (clear of the corner eye screws), z in [-0.005, 0]
      position_m: [0.0, 0.0, -0.0025]
    - name: Arduino Mega 2560 Rev3
      mass_kg: 0.037    # Arduino Mega 2560 Rev3 tech specs: weight 37 g, 101.52 × 53.3 mm
      size_m: [0.1015, 0.0533, 0.015]   # height ASSUMED (board, headers, USB-B jack)
      position_m: [0.0, -0.02335, -0.0125]  # y in [-0.05, 0.0033], z in [-0.02, -0.005] (on the standoffs)
    - name: 9 V battery   # ASSUMED on board: the seed says only "independently powered by a 5-voltage power source"
      mass_kg: 0.045    # Duracell MN1604 (6LR61) datasheet: average weight 45 g, 48.5 × 26.5 × 17.5 mm
      size_m: [0.0485, 0.0265, 0.0175]
      position_m: [0.0, -0.02335, -0.02875]  # under the Mega: z in [-0.0375, -0.02]
    - name: HX711 amplifiers, 4 boards   # one per load cell (8 load cells, seed §4.2.2); two stacks of four
      mass_kg: 0.012    # ASSUMED 3 g per breakout board (HX711 datasheet gives the chip only)
      size_m: [0.034, 0.021, 0.02]
      position_m: [0.025, 0.015, -0.015]   # x in [0.008, 0.042], y in [0.0045, 0.0255], z in [-0.025, -0.005]
    - name: HX711 amplifiers, 4 boards
      mass_kg: 0.012    # ASSUMED, as above
      size_m: [0.034, 0.021, 0.02]
      position_m: [-0.025, 0.015, -0.015]  # the mirror image in x
    - name: NRF24L01 radio module (HiLetgo)
      mass_kg: 0.004    # ASSUMED (29 × 15 mm board with its PCB antenna; no mass in the nRF24L01 datasheet)
      size_m: [0.029, 0.015, 0.012]
      position_m: [0.0, 0.038, -0.011]     # x in [-0.0145, 0.0145], y in [0.0305, 0.0455], z in [-0.017, -0.005]
gravity: 9.81           # m/s², g of the rig's weight and dynamics (the seed's value)
cable:
  diameter: 0.001       # chosen: the seed gives no diameter; used by the cable-interference test (3.4)
  youngs_modulus_pa: 76.0e9  # Kevlar (seed §4.2); the control simulation treats cables as inextensible
tension:
  min: 2.0              # seed §4: tension limits 2–30 N
  max: 30.0
