# The bench's own predictions for hand pushes (scenarios/hand/): not the papers' claims, so they quote no paper.
# Each number has its reason; none was tuned to the results (docs/claims.md, docs/hand.md).
paper: touchbench-hand
title: "Predictions: how far a person's hand moves each controller's arm, and what it costs them"
predictions: true
claims:
  - id: hand-held-arm-does-not-move
    scenarios: &tip [scenarios/hand/hand_tip_*.yaml]
    controllers: [position]
    kind: at_least
    metric: final_error_m
    aggregate: min
    value: 0.095
    reason: "the position controller holds its reference against every push (its motors' effort is 30 N m, a 40 N hand at 0.38 m makes 15 N m): the contact point moves less than 5 mm of the 100 mm the person wants"

  - id: hand-light-below-the-torque-deadband
    scenarios: [scenarios/hand/hand_tip_left_light.yaml, scenarios/hand/hand_tip_up_light.yaml]
    controllers: [admittance]
    kind: at_least
    metric: final_error_m
    aggregate: min
    value: 0.09
    reason: "a 5 N hand at 0.38 m makes at most 1.9 N m, under the torque loop's deadband (calibrated on fig5 to answer ~13.8 N at 0.41 m, ~5.7 N m): the arm moves less than 10 mm"

  - id: hand-light-skin-moves
    scenarios: [scenarios/hand/hand_tip_left_light.yaml, scenarios/hand/hand_tip_up_light.yaml]
    controllers: [skin]
    kind: at_most
    metric: final_error_m
    aggregate: median
    value: 0.08
    reason: "the skin answers 1-5 N touches (its light-touches claim), so a 5 N hand moves the arm at least 20 mm of the 100 mm"

  - id: hand-firm-yielding-costs-less-force
    scenarios: [scenarios/hand/hand_tip_left_firm.yaml, scenarios/hand/hand_tip_up_firm.yaml]
    controllers: [admittance, skin, hybrid]
    kind: at_most
    metric: hand_peak_force_n
    aggregate: median
    value: 35.0
    reason: "an arm that yields keeps the contact point closer to the hand's target than a held one, so the spring (400 N/m over 100 mm: 40 N against a held arm) never stretches to its full strength: the median peak force stays 5 N under it"
