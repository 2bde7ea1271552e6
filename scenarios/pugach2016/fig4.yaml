name: fig4
description: >
  Pugach et al. (2016) Experiment 1, Fig. 4: a push of up to 40 N at the tip (l = 0.41 m) on the
  position-controlled arm, which keeps its reference and rejects the push.
duration: 12.0
pushes:
  - {start: 2.0, duration: 7.0, peak: 40.0, profile: trapezoid, rise: 0.4, fall: 0.05, location: 0.41, direction: left}
