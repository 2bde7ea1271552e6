# Wang and Li 2010: the claims of the paper as code (docs/claims.md). Our copy drops the digits 0, 2, 4, 5, 6
# (and some letters: "eperiment", "teel-voltages"); quotes are as printed in ../shared/seeds/001_04544a047f2ab3b1.txt.
paper: wangli2010
title: "A study on a robotic arm contacting with human skin using tactile sensing feedback strategies"
claims:
  - id: ts-softens-the-first-contact
    quote: {text: "The TS strategies pla an important role mainl at the beginning phase of contact", file: 001_04544a047f2ab3b1.txt, line: 18}
    scenarios: [scenarios/wangli2010/exp1_without_ts.yaml, scenarios/wangli2010/exp1_with_ts.yaml]
    controllers: [hybrid]
    kind: ordering
    metric: first_contact_overshoot_n
    order: [exp1_without_ts, exp1_with_ts]
    direction: decreasing
    reason: "'the beginning phase of contact': the first contact's overshoot over the desired force is smaller with TS (strategy I's slow approach) than without"

  - id: ts-steadies-the-force
    quote: {text: "The force values (in red line) vibrates during all the time of the investigation period", file: 001_04544a047f2ab3b1.txt, line: 16}
    scenarios: [scenarios/wangli2010/exp1_without_ts.yaml, scenarios/wangli2010/exp1_with_ts.yaml]
    controllers: [hybrid]
    kind: ordering
    metric: force_rmse_n
    order: [exp1_without_ts, exp1_with_ts]
    direction: decreasing
    reason: "without TS the force 'vibrates', with TS it is 'steady': the RMS force error from first contact is larger without TS"

  - id: force-is-followed
    quote: {text: "The desired force is followed", file: 001_04544a047f2ab3b1.txt, line: 18}
    scenarios: [scenarios/wangli2010/exp1_with_ts.yaml, scenarios/wangli2010/exp1_without_ts.yaml, scenarios/wangli2010/exp2_soft.yaml, scenarios/wangli2010/exp2_hard.yaml]
    controllers: [hybrid]
    kind: at_most
    metric: force_rmse_n
    aggregate: max
    value: 1.0
    reason: "'followed' taken as an RMS force error of at most 1 N (a tenth of Exp. II's 10 N range) in every experiment, with TS and without"

  - id: hard-skin-fewer-cells
    quote: {text: "contacting with the hard object will produce large teel-voltage but less contacted area", file: 001_04544a047f2ab3b1.txt, line: 18}
    scenarios: [scenarios/wangli2010/exp2_soft.yaml, scenarios/wangli2010/exp2_hard.yaml]
    controllers: [hybrid]
    kind: ordering
    metric: pad_pressed_cells_max
    order: [exp2_soft, exp2_hard]
    direction: decreasing
    reason: "'less contacted area': the most pressed cells over Exp. II's 2-12 N, fewer on hard skin"

  - id: hard-skin-larger-voltages
    quote: {text: "the average teel-voltages produced in the eperiment of hard human skin is larger than the former eperiment", file: 001_04544a047f2ab3b1.txt, line: 18}
    scenarios: [scenarios/wangli2010/exp2_soft.yaml, scenarios/wangli2010/exp2_hard.yaml]
    controllers: [hybrid]
    kind: ordering
    metric: pad_mean_cell_voltage_v
    order: [exp2_hard, exp2_soft]
    direction: decreasing
    reason: "'average texel-voltages': the pressed cells' mean voltage at the fullest frame, larger on hard skin"

  - id: summed-voltage-tracks-the-force
    quote: {text: "identifies well with the force measured from si-ais force/torque sensor", file: 001_04544a047f2ab3b1.txt, line: 18}
    scenarios: [scenarios/wangli2010/exp2_soft.yaml, scenarios/wangli2010/exp2_hard.yaml]
    controllers: [hybrid]
    kind: correlates_with
    x: pad_voltage_sum_v
    y: fn_ft_n
    window_s: [1.0, 10.0]
    rho_at_least: 0.9
    reason: "'identifies well': Spearman rho of at least 0.9 between the summed texel voltage and the F/T sensor's normal force over each run's 2-12-2 N profile (median over soft and hard)"

  - id: fig2-convex-largest-on-skin
    quote: {text: "Under the same vertical force eerted (=N), the corresponding teel-voltages measured from the contacted tactile sensor cells", file: 001_04544a047f2ab3b1.txt, line: 12}
    scenarios: [scenarios/wangli2010/fig2_convex_skin.yaml, scenarios/wangli2010/fig2_flat_skin.yaml, scenarios/wangli2010/fig2_concave_skin.yaml]
    controllers: [hybrid]
    kind: ordering
    metric: pad_max_cell_voltage_v
    order: [fig2_convex_skin, fig2_flat_skin, fig2_concave_skin]
    direction: decreasing
    reason: "Fig. 2(b, e, h): at the same force the convex contact's cells read highest and the concave's lowest (the largest cell voltage)"

  - id: fig2-convex-largest-on-rigid
    quote: {text: "the eperiments are also made respectivel on three kinds of surfaces(flat, concave and conve) of hard object with the same force", file: 001_04544a047f2ab3b1.txt, line: 12}
    scenarios: [scenarios/wangli2010/fig2_convex_rigid.yaml, scenarios/wangli2010/fig2_flat_rigid.yaml, scenarios/wangli2010/fig2_concave_rigid.yaml]
    controllers: [hybrid]
    kind: ordering
    metric: pad_max_cell_voltage_v
    order: [fig2_convex_rigid, fig2_flat_rigid, fig2_concave_rigid]
    direction: decreasing
    reason: "Fig. 2(c, f, i): the same ordering on a hard object"

  - id: fig2-rigid-larger-voltage
    quote: {text: "contacting with the hard object will produce large teel-voltage but less contacted area", file: 001_04544a047f2ab3b1.txt, line: 18}
    scenarios: [scenarios/wangli2010/fig2_flat_rigid.yaml, scenarios/wangli2010/fig2_flat_skin.yaml]
    controllers: [hybrid]
    kind: ordering
    metric: pad_max_cell_voltage_v
    order: [fig2_flat_rigid, fig2_flat_skin]
    direction: decreasing
    reason: "at the same force a rigid flat object gives a larger cell voltage than flat skin"

  - id: fig2-rigid-smaller-area
    quote: {text: "contacting with the hard object will produce large teel-voltage but less contacted area", file: 001_04544a047f2ab3b1.txt, line: 18}
    scenarios: [scenarios/wangli2010/fig2_flat_skin.yaml, scenarios/wangli2010/fig2_flat_rigid.yaml]
    controllers: [hybrid]
    kind: ordering
    metric: pad_pressed_cells_max
    order: [fig2_flat_skin, fig2_flat_rigid]
    direction: decreasing
    reason: "and fewer pressed cells"
