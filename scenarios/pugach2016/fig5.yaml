name: fig5
description: >
  Pugach et al. (2016) Experiment 1, Fig. 5: two pushes at the tip (l = 0.41 m), rising at ~13.8 N/s,
  means ~30 N (left) and ~34 N (right). The measured-torque admittance is calibrated on this file.
duration: 25.0
pushes:
  - {start: 4.1, duration: 7.3, peak: 38.0, profile: trapezoid, rise: 0.38, fall: 0.04, location: 0.41, direction: left}
  - {start: 14.3, duration: 8.1, peak: 42.5, profile: trapezoid, rise: 0.38, fall: 0.04, location: 0.41, direction: right}
