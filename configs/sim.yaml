# hlrobot against the MuJoCo KRC emulator. configs/real_lwr.yaml differs only in `driver`.
robot:
  name: lwr
  model: kuka_lwr4plus
  mount: anthropomorphic
human:
  body_height_m: 1.75
controller: controllers/default.yaml
safety:
  preset: lwr4_datasheet
tasks: tasks/paper.yaml
driver:
  # the FRI driver towards the MuJoCo KRC emulator (sim_server); real_lwr.yaml: kind fri
  kind: fri_emulator
  fri:
    local_port: 49938
    krc_host: 127.0.0.1
    mailbox: stanford
    strategy: joint_impedance
  simulator:
    # realtime: the KRC's wall-clock cycle (hlrobot run/serve/sim); hlrobot demo checks the host
    # first (--timing auto: realtime if it holds 1 kHz, else lockstep); experiment uses lockstep
    timing: realtime
    # 1 kHz: the KRL program on the robot calls friOpen(1) (the published FRIControl.src calls
    # friOpen(2); without this line the emulator runs that program's 2 ms cycle)
    cycle_s: 0.001
    physics_dt_s: 0.0005
    remote_host: 127.0.0.1
    remote_port: 49938
    local_port: 49937
    mailbox: stanford
    # a ready posture in front of the anthropomorphic mount's shoulder
    q_initial_rad: [0.3, 0.7, 0.2, -1.0, 0.1, 0.5, 0.0]
bus:
  mode: peer
  multicast_scouting: false
