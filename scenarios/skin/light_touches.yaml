name: light_touches
description: >
  Light touches, 1-5 N with a fingertip (10 mm), at two places along the link and on all four sides:
  the paper claims the skin controller responds to touches the measured torque cannot act on.
duration: 26.0
pushes:
  - {start: 1.0, duration: 1.5, peak: 1.0, location: 0.35, direction: left}
  - {start: 4.0, duration: 1.5, peak: 2.0, location: 0.35, direction: right}
  - {start: 7.0, duration: 1.5, peak: 3.0, location: 0.35, direction: up}
  - {start: 10.0, duration: 1.5, peak: 5.0, location: 0.35, direction: down}
  - {start: 13.0, duration: 1.5, peak: 1.0, location: 0.20, direction: right}
  - {start: 16.0, duration: 1.5, peak: 2.0, location: 0.20, direction: left}
  - {start: 19.0, duration: 1.5, peak: 3.0, location: 0.20, direction: down}
  - {start: 22.0, duration: 1.5, peak: 5.0, location: 0.20, direction: up}
