# Model variants: every claim runs under each (docs/claims.md). A variant overrides sensor profiles (a preset
# name, or fields over the scenario's own profile), the contact skin body's presets, and controller parameters
# (between a scenario's controllers.NAME and a label's).
variants:
  - id: default
    description: "the shipped models, as every run uses them"

  - id: paper-min-torque
    description: "the controller's deadband at the paper's 'minimum torque required (1 N·m)' (line 165), the sensor as default"
    controllers: {admittance: {deadband_nm: 1.0}}

  - id: pugach-sensor-deadzone
    description: >
      Exp. 1's "13,8N ... before joint torque starts to change" (line 110) read as the sensor's: the torque sensor
      reads 0 below 4.4 N m (a firmware dead zone after noise and quantisation), the controller's deadband is the
      paper's 1 N m. 4.4 N m is CHOSEN so that fig5 responds at ~13.8 N (13.82 N, 0.97 s, median of seeds 0-5),
      as the default deadband was. The skin learns from what this sensor measures (its own model).
    sensors: {torque: {deadzone_nm: 4.4}}
    controllers: {admittance: {deadband_nm: 1.0}, skin: {training_torque: run}}
    trains_skin: true

  - id: noisy-x2
    description: "every sensor's white noise and offset drift at twice the default values (written out)"
    sensors:
      torque: {noise_std_nm: 0.5, bias_drift_nm_per_sqrt_s: 0.04}
      skin: {noise_std_v: 0.004, bias_drift_v_per_sqrt_s: 1.0e-4}
      taxels: {noise_std_v: 0.01, bias_drift_v_per_sqrt_s: 4.0e-4}
      pad: {noise_std_v: 0.01, bias_drift_v_per_sqrt_s: 4.0e-4}
      ft: {noise_std_n: 0.1, noise_std_nm: 0.004, bias_drift_n_per_sqrt_s: 0.004, bias_drift_nm_per_sqrt_s: 2.0e-4}
    trains_skin: true

  - id: ideal-sensors
    description: "every sensor ideal: no noise, offset, drift, delay, hysteresis or quantisation"
    sensors: {torque: ideal, skin: ideal, taxels: ideal, pad: ideal, ft: ideal}
    trains_skin: true

  - id: wangli-skin-alt
    description: >
      the other text-consistent skin pair (docs/wangli.md): soft D_k 20 N s/m, K_k 400 N/m (only dropped digits);
      hard D_k 115 N s/m (reads "11"), K_k 1350 N/m (reads "13")
    skin_body:
      soft: {damping_ns_m: 20.0, stiffness_n_m: 400.0}
      hard: {damping_ns_m: 115.0, stiffness_n_m: 1350.0}
