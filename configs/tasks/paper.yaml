# Table I of Averta et al.: initial and final postures of the paradigmatic human arm [rad],
# exactly as printed (dof 1..7). hlrobot.model.human_arm maps this convention onto its own
# joint convention (see the mapping and its plausibility check there).
# Durations: the paper gives none. 3.0 s keeps the robot's EE below 1 m/s (the safety
# section's ee_speed_max_m_s) on all four tasks once the hand path is scaled by L_r/L_h = 1.33
# (2.0 s gives 1.1 m/s on T.1 around the obstacles and 1.4 m/s on T.4). T.4 gets 4.5 s: in the
# anthropomorphic mount its mapped path needs the LWR's A3 (E1) at 100 % of the safety filter's
# speed limit at 3.0 s (the self-feeding motion folds the elbow fully, which the robot's
# redundancy turns into fast E1 motion), and 1.5 x the time brings that to ~2/3.
angles_convention: paper_table1
tasks:
  T1:
    description: "translation from the right to the left side of the body in the transverse plane"
    q0_rad: [-0.31, -0.58, -0.8, 0.47, -1.23, 0.22, 0.65]
    q_fin_rad: [-0.33, 0.34, -0.39, 0.44, -0.69, 0.36, 0.15]
    duration_s: 3.0
  T2:
    description: "movement towards a pose in front of the body, in the sagittal plane"
    q0_rad: [0.09, -0.79, -0.62, 0.65, -1.50, 0.06, 0.76]
    q_fin_rad: [0.65, -0.40, 0.07, 0.79, -1.32, 0.87, 0.63]
    duration_s: 3.0
  T3:
    description: "arm elevation towards a point above the head"
    q0_rad: [-0.48, -0.07, -0.71, 0.03, -0.86, 0.52, 0.47]
    q_fin_rad: [-1.67, -0.68, -0.33, -0.21, -0.09, -0.26, 0.52]
    duration_s: 3.0
  T4:
    description: "reaching movement towards the face (self-feeding)"
    q0_rad: [-0.28, -0.86, -0.92, 0.86, -1.52, -0.12, 0.77]
    q_fin_rad: [0.65, -0.78, -0.12, 2.18, -1.52, 0.57, 0.59]
    duration_s: 4.5
scenes:
  none: []
  # The two obstacles of Sec. IV ("two obstacles on the table (20x30 cm cylinder - height equal
  # to 20; and 20x30x40 cm parallelepiped - height equal to 40, at a center-to-center distance of
  # approx. 10 cm)"). The paper gives no placement; this one is hlrobot's. Planning frame: origin
  # at the right shoulder (glenohumeral centre), x forward, y to the left, z up; metres.
  # - Sizes: the cylinder's two numbers are its diameter (30 cm) and height (20 cm, "height equal
  #   to 20"); the box is 20 x 30 cm on the table and 40 cm high.
  # - "center-to-center ... 10 cm" cannot be literal (the footprints would overlap: 15 cm radius
  #   plus at least 10 cm half-width), so it is read as 10 cm between the facing sides along the
  #   line joining the centres: centre distance 0.15 + 0.10 + 0.15 = 0.40 m (the box's 20 x 40 cm
  #   face looks at the cylinder).
  # - Table: both stand on a virtual table top at z = -0.56 m (15 cm below the lowest point of
  #   T.1's free fingertip path, 0.84 m above the floor for a 1.75 m tall subject); the table
  #   itself is not an obstacle.
  # - Where: across T.1's free path (human_arm model, H = 1.75 m: the fingertip sweeps from
  #   (0.48, -0.26, -0.41) to (0.59, 0.30, -0.24)). The cylinder stands under the left part of
  #   the sweep, the box ahead of its right part, the line from cylinder to box pointing 75 deg
  #   to the right of forward, the box turned 15 deg (yaw) so that its side faces the cylinder.
  #   The free Eq. 3 motion of T.1 runs about 3 cm into each; the start and goal postures of
  #   T.1-T.4 keep at least 4 cm from both, so every task can be planned in this scene.
  paper:
    - name: cylinder
      kind: cylinder
      center_m: [0.625, 0.15, -0.46]
      radius_m: 0.15
      length_m: 0.20
    - name: box
      kind: box
      center_m: [0.729, -0.236, -0.36]
      size_m: [0.20, 0.30, 0.40]
      rpy_rad: [0.0, 0.0, 0.2618]
  # Fig. 5-like placement (`hlrobot experiment`'s obstacle scene): the same table top (z = -0.56 m) and sizes as `paper`, the
  # same reading of "center-to-center ... 10 cm" (10 cm between the facing sides, centres 0.40 m
  # apart, the box's 20 x 40 cm face towards the cylinder). The 20 cm cylinder stands under the
  # middle of T.1's sweep, so the hand passes over it (the free Eq. 3 motion of T.1 runs 2.9 cm
  # into it, hand capsule); the 40 cm box stands forward-left of it (the line from cylinder to box
  # 60 deg left of forward, box yawed -30 deg), beside T.1's goal: the free motion passes 8 cm
  # from it. Only one obstacle is in T.1's way, so one correction, not two in different
  # directions within 0.3 s as in `paper`, whose T.1 plan has two hand-speed peaks (README, "The
  # method, as implemented"); here T.1 plans with 2 fPCs and one peak.
  fig5:
    - name: cylinder
      kind: cylinder
      center_m: [0.60, 0.15, -0.46]
      radius_m: 0.15
      length_m: 0.20
    - name: box
      kind: box
      center_m: [0.80, 0.4964, -0.36]
      size_m: [0.20, 0.30, 0.40]
      rpy_rad: [0.0, 0.0, -0.5236]
