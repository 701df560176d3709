# Search spaces of the same-budget tuning (docs/baselines.md §4): per controller, parameter ->
# {low, high[, log]}. `outer.*` are the Kanayama outer loop's gains, searched with every
# controller; `switching_scale_v`/`_w` multiply the switching gain computed from the uncertainty
# bound; 2TSM's `t_conv` (s) and `alpha` give gamma1 and gamma2 by the design rule (thesis 3.17);
# `lipschitz_scale` times the robot's design jerk bounds the differentiator's input;
# `yaw_friction` (N m) and `friction_band` (rad/s) the casters' friction feedforward, and
# `outer.dead_band` (1/m) the outer loop's dead band on its steering correction, searched with
# every controller.
pid:
  outer.kx: {low: 0.5, high: 6.0, log: true}
  outer.ky: {low: 2.0, high: 40.0, log: true}
  outer.kth: {low: 1.0, high: 12.0, log: true}
  outer.dead_band: {low: 0.0, high: 0.3}
  yaw_friction: {low: 0.0, high: 30.0}
  friction_band: {low: 0.005, high: 0.1, log: true}
  kp: {low: 10.0, high: 200.0, log: true}
  ki: {low: 1.0, high: 2000.0, log: true}
  kd: {low: 0.01, high: 10.0, log: true}
  derivative_tau: {low: 0.005, high: 0.1, log: true}
lsm:
  outer.kx: {low: 0.5, high: 6.0, log: true}
  outer.ky: {low: 2.0, high: 40.0, log: true}
  outer.kth: {low: 1.0, high: 12.0, log: true}
  outer.dead_band: {low: 0.0, high: 0.3}
  yaw_friction: {low: 0.0, high: 30.0}
  friction_band: {low: 0.005, high: 0.1, log: true}
  gamma: {low: 1.0, high: 30.0, log: true}
  switching_scale_v: {low: 0.1, high: 30.0, log: true}
  switching_scale_w: {low: 0.1, high: 30.0, log: true}
lsm-bl:
  outer.kx: {low: 0.5, high: 6.0, log: true}
  outer.ky: {low: 2.0, high: 40.0, log: true}
  outer.kth: {low: 1.0, high: 12.0, log: true}
  outer.dead_band: {low: 0.0, high: 0.3}
  yaw_friction: {low: 0.0, high: 30.0}
  friction_band: {low: 0.005, high: 0.1, log: true}
  gamma: {low: 1.0, high: 30.0, log: true}
  switching_scale_v: {low: 0.1, high: 30.0, log: true}
  switching_scale_w: {low: 0.1, high: 30.0, log: true}
  boundary_layer: {low: 0.005, high: 1.0, log: true}
ntsm:
  outer.kx: {low: 0.5, high: 6.0, log: true}
  outer.ky: {low: 2.0, high: 40.0, log: true}
  outer.kth: {low: 1.0, high: 12.0, log: true}
  outer.dead_band: {low: 0.0, high: 0.3}
  yaw_friction: {low: 0.0, high: 30.0}
  friction_band: {low: 0.005, high: 0.1, log: true}
  gamma: {low: 1.0, high: 30.0, log: true}
  ratio: {low: 1.1, high: 1.9}
  switching_scale_v: {low: 0.1, high: 30.0, log: true}
  switching_scale_w: {low: 0.1, high: 30.0, log: true}
ntsm-bl:
  outer.kx: {low: 0.5, high: 6.0, log: true}
  outer.ky: {low: 2.0, high: 40.0, log: true}
  outer.kth: {low: 1.0, high: 12.0, log: true}
  outer.dead_band: {low: 0.0, high: 0.3}
  yaw_friction: {low: 0.0, high: 30.0}
  friction_band: {low: 0.005, high: 0.1, log: true}
  gamma: {low: 1.0, high: 30.0, log: true}
  ratio: {low: 1.1, high: 1.9}
  switching_scale_v: {low: 0.1, high: 30.0, log: true}
  switching_scale_w: {low: 0.1, high: 30.0, log: true}
  boundary_layer: {low: 0.005, high: 1.0, log: true}
2tsm:
  outer.kx: {low: 0.5, high: 6.0, log: true}
  outer.ky: {low: 2.0, high: 40.0, log: true}
  outer.kth: {low: 1.0, high: 12.0, log: true}
  outer.dead_band: {low: 0.0, high: 0.3}
  yaw_friction: {low: 0.0, high: 30.0}
  friction_band: {low: 0.005, high: 0.1, log: true}
  alpha: {low: 0.5, high: 0.9}
  t_conv: {low: 0.3, high: 3.0, log: true}
  switching_scale_v: {low: 0.1, high: 50.0, log: true}
  switching_scale_w: {low: 0.1, high: 50.0, log: true}
  lipschitz_scale: {low: 1.0, high: 10.0, log: true}
  feedforward: {low: 0.5, high: 1.0}
  boundary_layer: {low: 0.01, high: 3.0, log: true}
