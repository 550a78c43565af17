# KUKA LWR 4+ — the single source of truth for hlrobot's robot model.
# hlrobot.model.description turns this file into the Pinocchio model (control), the
# MuJoCo MJCF (simulation) and a URDF (export, `hlrobot model export`).
name: kuka_lwr4plus
provenance: |
  Kinematics: the URDF-style chain of the ROS kuka-lwr description as quoted in
  shared/specs/lwr4-model.md (joint origins offset along the parent z by
  0.11, 0.2005, 0.20, 0.20, 0.20, 0.19, 0.078 m; axes z, -y, z, +y, z, -y, z),
  numerically equal to the standard DH table of the same spec (tested).
  Limits: the datasheet values of the same spec (position, velocity, torque).
  Inertials: hlrobot's own; no public identified, physically consistent set exists.
  Each link is a solid cylinder of the given mass, with radius set to the link
  housing (0.065 m shoulder links down to 0.04 m at the flange) and length equal
  to the segment it spans, its centre of mass on the segment axis, placed towards
  the heavier joint housing. Tensors are the cylinder formulas
  (Ixx = Iyy = m (3 r^2 + L^2) / 12, Izz = m r^2 / 2) about the COM, rounded to
  1e-6 kg m^2, so they are positive definite and satisfy the triangle inequality.
  Masses: base 2.0, links 1-7 2.7, 2.7, 2.4, 2.4, 1.9, 1.5, 0.4 kg (16.0 kg total,
  datasheet "about 16 kg").
  Armature (reflected rotor inertia seen through the joint-torque loop): chosen,
  decreasing from the big base drives to the wrist; it gives the wrist a physical
  inertia floor, as on the real arm, and keeps a 1 kHz explicit torque loop stable.
base:
  name: base_link
  inertial: {mass_kg: 2.0, com_m: [0.0, 0.0, 0.055], inertia_kgm2: [0.004467, 0.004467, 0.0049, 0.0, 0.0, 0.0]}
  collision:
    - {radius_m: 0.07, from_m: [0.0, 0.0, 0.0], to_m: [0.0, 0.0, 0.05]}
joints:
  - name: A1
    origin_xyz_m: [0.0, 0.0, 0.11]
    axis: [0.0, 0.0, 1.0]
    position_limit_deg: 170.0
    velocity_limit_deg_s: 110.0
    torque_limit_nm: 176.0
    armature_kgm2: 0.20
    link:
      name: link1
      inertial: {mass_kg: 2.7, com_m: [0.0, 0.0, 0.12], inertia_kgm2: [0.011897, 0.011897, 0.005704, 0.0, 0.0, 0.0]}
      collision:
        - {radius_m: 0.065, from_m: [0.0, 0.0, 0.0], to_m: [0.0, 0.0, 0.2005]}
  - name: A2
    origin_xyz_m: [0.0, 0.0, 0.2005]
    axis: [0.0, -1.0, 0.0]
    position_limit_deg: 120.0
    velocity_limit_deg_s: 110.0
    torque_limit_nm: 176.0
    armature_kgm2: 0.20
    link:
      name: link2
      inertial: {mass_kg: 2.7, com_m: [0.0, 0.0, 0.08], inertia_kgm2: [0.011852, 0.011852, 0.005704, 0.0, 0.0, 0.0]}
      collision:
        - {radius_m: 0.065, from_m: [0.0, 0.0, 0.09], to_m: [0.0, 0.0, 0.20]}
  - name: E1
    origin_xyz_m: [0.0, 0.0, 0.20]
    axis: [0.0, 0.0, 1.0]
    position_limit_deg: 170.0
    velocity_limit_deg_s: 128.0
    torque_limit_nm: 100.0
    armature_kgm2: 0.10
    link:
      name: link3
      inertial: {mass_kg: 2.4, com_m: [0.0, 0.0, 0.12], inertia_kgm2: [0.01016, 0.01016, 0.00432, 0.0, 0.0, 0.0]}
      collision:
        - {radius_m: 0.06, from_m: [0.0, 0.0, 0.0], to_m: [0.0, 0.0, 0.11]}
  - name: A3
    origin_xyz_m: [0.0, 0.0, 0.20]
    axis: [0.0, 1.0, 0.0]
    position_limit_deg: 120.0
    velocity_limit_deg_s: 128.0
    torque_limit_nm: 100.0
    armature_kgm2: 0.10
    link:
      name: link4
      inertial: {mass_kg: 2.4, com_m: [0.0, 0.0, 0.08], inertia_kgm2: [0.01016, 0.01016, 0.00432, 0.0, 0.0, 0.0]}
      collision:
        - {radius_m: 0.06, from_m: [0.0, 0.0, 0.09], to_m: [0.0, 0.0, 0.20]}
  - name: A4
    origin_xyz_m: [0.0, 0.0, 0.20]
    axis: [0.0, 0.0, 1.0]
    position_limit_deg: 170.0
    velocity_limit_deg_s: 204.0
    torque_limit_nm: 100.0
    armature_kgm2: 0.05
    link:
      name: link5
      inertial: {mass_kg: 1.9, com_m: [0.0, 0.0, 0.11], inertia_kgm2: [0.007153, 0.007153, 0.002874, 0.0, 0.0, 0.0]}
      collision:
        - {radius_m: 0.055, from_m: [0.0, 0.0, 0.0], to_m: [0.0, 0.0, 0.10]}
  - name: A5
    origin_xyz_m: [0.0, 0.0, 0.19]
    axis: [0.0, -1.0, 0.0]
    position_limit_deg: 120.0
    velocity_limit_deg_s: 184.0
    torque_limit_nm: 38.0
    armature_kgm2: 0.03
    link:
      name: link6
      inertial: {mass_kg: 1.5, com_m: [0.0, 0.0, 0.02], inertia_kgm2: [0.001698, 0.001698, 0.001875, 0.0, 0.0, 0.0]}
      collision:
        - {radius_m: 0.05, from_m: [0.0, 0.0, 0.0], to_m: [0.0, 0.0, 0.0]}
  - name: A6
    origin_xyz_m: [0.0, 0.0, 0.078]
    axis: [0.0, 0.0, 1.0]
    position_limit_deg: 170.0
    velocity_limit_deg_s: 184.0
    torque_limit_nm: 38.0
    armature_kgm2: 0.03
    link:
      name: link7
      inertial: {mass_kg: 0.4, com_m: [0.0, 0.0, -0.01], inertia_kgm2: [0.000173, 0.000173, 0.00032, 0.0, 0.0, 0.0]}
      collision:
        - {radius_m: 0.04, from_m: [0.0, 0.0, -0.02], to_m: [0.0, 0.0, 0.0]}
# Named frames (positions in the link frame at q = 0; the tool frame is added from the robot config).
frames:
  - {name: base, link: base_link}
  - {name: shoulder, link: link2, doc: "A2 axis (shoulder), 0.3105 m above the base"}
  - {name: elbow, link: link4, doc: "A3 axis (elbow), 0.40 m from the shoulder"}
  - {name: wrist, link: link6, doc: "A5 axis (wrist centre), 0.39 m from the elbow"}
  - {name: flange, link: link7, doc: "mounting flange, 0.078 m from the wrist; 1.1785 m above the base at q = 0"}
tool_parent: flange
# The links as capsules between named frames, radii of the link housings: the robot's own
# clearance to the scene on the executed motion (hlrobot.app.robot_clearance).
link_capsules:
  - {name: base_column, from_frame: base, to_frame: shoulder, radius_m: 0.07}
  - {name: upper_arm, from_frame: shoulder, to_frame: elbow, radius_m: 0.065}
  - {name: forearm, from_frame: elbow, to_frame: wrist, radius_m: 0.06}
  - {name: wrist, from_frame: wrist, to_frame: flange, radius_m: 0.05}
# Per mount preset (hlrobot.model.mount): a comfortable posture (elbow bent, wrist mid-range;
# the emulator's default start and an IK seed that keeps the arm on a branch away from the
# limits) and where the virtual human's shoulder sits relative to the robot's (world frame).
mounts:
  industrial:
    ready_posture_rad: [0.0, 0.5, 0.0, -1.2, 0.0, 0.6, 0.0]
    human_shoulder_offset_m: [-0.074, 0.032, 0.241]
    provenance: |
      Offset chosen by tools/shoulder_placement.py: the offset at which every mapped path of
      T.1-T.4, free and around the paper's obstacles, is followed by IK within the joint limits
      (12 waypoints, from the ready posture and its variants, as execute() checks) with the
      largest closest approach to a limit (Nelder-Mead, 30 evaluations; 2026-12-16: 8/8 paths
      reachable, smallest margin 0.266 rad at T.4; at the former (0, 0, 0.20) T.2 missed by
      2.6 mm with A4 at its limit).
  anthropomorphic:
    ready_posture_rad: [0.3, 0.7, 0.2, -1.0, 0.1, 0.5, 0.0]
    human_shoulder_offset_m: [-0.092, 0.058, 0.205]
    provenance: |
      Offset chosen by tools/shoulder_placement.py (as for industrial): on the robot's own
      shoulder T.4's path misses by 191 mm (A3 at its limit: the hand comes closer to the
      shoulder than the robot's elbow folds); here all 8 paths are reachable. At Table I's
      3.0 s T.4 then needed E1 at 100.1 % of the safety filter's speed limit (a safety hold);
      with T.4 at 4.5 s (configs/tasks/paper.yaml) all 8 cells complete (2026-12-17).
