# Pugach et al. 2016: the claims of the paper as code (docs/claims.md). Each fuzzy word is a number here, with
# its reason. Quotes are checked against ../shared/seeds/000_6d26e6ff029d48e6.txt at the line given.
paper: pugach2016
title: "Touch-based admittance control of a robotic arm using neural learning of an artificial skin"
claims:
  - id: light-touches-skin-responds
    quote: {text: "by the soft touch on all the tactile surface", file: 000_6d26e6ff029d48e6.txt, line: 5}
    scenarios: [scenarios/skin/light_touches.yaml]
    controllers: [skin]
    kind: responds
    share_at_least: 1.0
    reason: "'all the tactile surface': every light touch (1-5 N at 0.20 and 0.35 m) gets a response"

  - id: light-touches-admittance-misses
    quote: {text: "the tactile-motor learning gives better interactive experiments than the admittance control", file: 000_6d26e6ff029d48e6.txt, line: 5}
    scenarios: [scenarios/skin/light_touches.yaml]
    controllers: [admittance]
    kind: does_not_respond
    share_at_most: 0.25
    reason: "light touches give 0.2-1.75 N m, below what the measured-torque loop answered in Exp. 1 (13.8 N at 0.41 m, 5.7 N m); at most a quarter may get through"

  - id: near-joint-skin-responds
    quote: {text: "even when the torque is not detectable (force applied near the joint)", file: 000_6d26e6ff029d48e6.txt, line: 5}
    scenarios: [scenarios/skin/near_joint.yaml]
    controllers: [skin]
    kind: responds
    share_at_least: 1.0
    reason: "every push near the joint (20 N at 0.10-0.15 m) gets a response"

  - id: near-joint-admittance-misses
    quote: {text: "even when the torque is not detectable (force applied near the joint)", file: 000_6d26e6ff029d48e6.txt, line: 5}
    scenarios: [scenarios/skin/near_joint.yaml]
    controllers: [admittance]
    kind: does_not_respond
    share_at_most: 0.2
    reason: "'not detectable': at most one of the five near-joint pushes gets a response from the torque loop"

  - id: skin-answers-faster
    quote: {text: "the tactile-motor learning gives better interactive experiments than the admittance control", file: 000_6d26e6ff029d48e6.txt, line: 5}
    scenarios: &pure
      - scenarios/directions/dir_mid_left.yaml
      - scenarios/directions/dir_mid_right.yaml
      - scenarios/directions/dir_mid_up.yaml
      - scenarios/directions/dir_mid_down.yaml
      - scenarios/directions/dir_tip_left.yaml
      - scenarios/directions/dir_tip_right.yaml
      - scenarios/directions/dir_tip_up.yaml
      - scenarios/directions/dir_tip_down.yaml
    controllers: [skin, admittance]
    kind: faster_than
    reason: "'better interactive experiments', read as the arm answering a firm push sooner (median delay over the pure pushes)"

  - id: direction-right-70-percent
    quote: {text: "The neurons are robust in 70 percent of the time.", file: 000_6d26e6ff029d48e6.txt, line: 165}
    scenarios: *pure
    controllers: [skin]
    kind: at_least
    metric: estimate_direction_accuracy
    aggregate: median
    value: 0.7
    reason: "the paper's 70 percent (Fig. 9b) as a floor on the median share of samples whose 4-class direction is right"

  - id: direction-error-within-45-deg
    quote: {text: "The diagram displays a strong correlation between the estimated direction of the torque by the four neurons and the real ground truth direction.", file: 000_6d26e6ff029d48e6.txt, line: 165}
    scenarios: *pure
    controllers: [skin]
    kind: at_most
    metric: direction_error_deg
    aggregate: median
    value: 45.0
    reason: "a 4-class direction is right when the estimate is within 45 deg of the truth: 'strong correlation' read as a median error under that"

  - id: torque-error-much-less-than-1-nm
    quote: {text: "this error is much less than the minimum torque required", file: 000_6d26e6ff029d48e6.txt, line: 165}
    scenarios: *pure
    controllers: [skin]
    kind: at_most
    metric: torque_error_rms_nm
    aggregate: median
    value: 0.5
    reason: "'much less than' 1 N m taken as at most half of it, for the median RMS torque error over the pure pushes (Fig. 9a)"

  - id: estimate-falls-toward-the-joint
    quote: {text: "We can observe that the torque value decreases as we approach the joint axis.", file: 000_6d26e6ff029d48e6.txt, line: 175}
    scenarios:
      - scenarios/pugach2016/fig10.yaml
      - name: fig10-right
        description: "fig10's pushes, to the right (Fig. 10 in the other direction)"
        duration: 16.0
        pushes:
          - {start: 1.0, duration: 3.0, peak: 20.0, profile: trapezoid, location: 0.39, direction: right}
          - {start: 6.0, duration: 3.0, peak: 20.0, profile: trapezoid, location: 0.25, direction: right}
          - {start: 11.0, duration: 3.0, peak: 20.0, profile: trapezoid, location: 0.11, direction: right}
    controllers: [skin]
    kind: increasing_with
    metric: estimate_plateau_nm
    field: location
    rho_at_least: 0.8
    reason: "the estimate held on each push's plateau rises with the distance from the joint, both directions pooled: Spearman rho at least 0.8 over the six pushes"

  - id: fig5-responds-after-1-s
    quote: {text: "after a time lag of  $\\Delta t = 1s$  external force  $13.8N$", file: 000_6d26e6ff029d48e6.txt, line: 117}
    scenarios: [scenarios/pugach2016/fig5.yaml]
    controllers: [admittance]
    kind: between
    metric: delay_s
    aggregate: median
    low: 0.9
    high: 1.1
    calibration: true
    reason: "the paper's 1 s within 10%; the deadband was calibrated to this file, so this checks the calibration, not the model"

  - id: fig5-responds-at-13-8-n
    quote: {text: "after a time lag of  $\\Delta t = 1s$  external force  $13.8N$", file: 000_6d26e6ff029d48e6.txt, line: 117}
    scenarios: [scenarios/pugach2016/fig5.yaml]
    controllers: [admittance]
    kind: between
    metric: deadband_force_n
    aggregate: median
    low: 12.4
    high: 15.2
    calibration: true
    reason: "the paper's 13.8 N within 10% (calibrated, as above)"

  - id: no-false-motion-when-idle
    quote: {text: "there is no joint torque caused by physical interaction on the time range 0 to 4.1s", file: 000_6d26e6ff029d48e6.txt, line: 117}
    scenarios: [scenarios/idle.yaml]
    controllers: [admittance, skin]
    kind: at_most
    metric: false_motion_deg
    aggregate: max
    value: 0.5
    reason: "with nobody touching, the arm stays within 0.5 deg over 60 s (the behaviour contract's bound)"
