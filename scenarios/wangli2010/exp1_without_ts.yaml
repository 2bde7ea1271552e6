# Wang and Li (2010) Experiment I, without tactile-sensing feedback (TS off): force from the F/T sensor alone: the tool
# approaches the forearm (soft skin), presses with a constant 5 N normal force and follows an 80 mm path.
kind: contact
description: "Wang-Li Exp. I without TS: 80 mm path on the forearm at 5 N (value lost in our copy)"
robot: wangli2link
duration: 8.0
skin: soft
task:
  desired_force_n: 5.0
  approach_gap_m: 0.005
  path_length_m: 0.08
  path_start_s: 3.0
  path_duration_s: 4.0
controllers:
  hybrid: {ts_strategies: []}
