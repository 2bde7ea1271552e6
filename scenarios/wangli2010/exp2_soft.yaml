# Wang and Li (2010) Experiment II on soft skin (the forearm): the tool holds one point while the desired
# normal force changes over a 10 N range (our copy reads "1? N"; CHOSEN: 2 -> 12 -> 2 N), TS I-IV on.
kind: contact
description: "Wang-Li Exp. II, soft skin: hold a point, desired force 2 -> 12 -> 2 N"
robot: wangli2link
duration: 10.0
skin: soft
task:
  desired_force_n: [[0.0, 2.0], [2.0, 2.0], [4.0, 12.0], [6.0, 12.0], [8.0, 2.0]]
  approach_gap_m: 0.005
  path_length_m: 0.0
