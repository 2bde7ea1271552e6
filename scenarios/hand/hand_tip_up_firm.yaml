name: hand_tip_up_firm
description: "A person moves the contact point 10 cm up at 0.38 m within 2 s and holds it there for 2 s: a firm hand (strength 40 N); the hand's stiffness and damping are the defaults (bench/spec/hand.py)."
duration: 5.0
pushes:
  - {start: 0.5, duration: 4.0, peak: 40.0, profile: hand, target_m: 0.10, move_s: 2.0, location: 0.38, direction: up}
