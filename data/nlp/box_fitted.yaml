# Kinematic box fitted by `landkit fit-box` (toolkit/fit/box_fit.h), the "fitted" box of
# `landkit box-validate`. Provenance (the values reproduced bit-identically 2026-12-14 from the
# committed data):
#   landkit foot-sweep --pitch-step 5 --budget 2 --out OUT     # -> data/box/foot_sweep_pitch5.csv
#   landkit fit-box --data data/box/foot_sweep_pitch5.csv --out FIT   # Huber, v_max fixed 2 m/s,
#                                                                       # bootstrap 200, seed 1
# i.e. FIT/box_fitted.yaml; the fit's own comment lines follow. Validation: reports/box_fit.md.
# Kinematic box fitted by `landkit fit-box` (toolkit/fit/box_fit.h) from data/box/foot_sweep_pitch5.csv
# (808 usable rows of 840), loss huber; base box data/nlp/box_hand_tuned.yaml.
# b_max_x = 0.012587436178130627 +- 0.004574318918202991 (bootstrap +- 0.005716277740276769) m (base 0.04525468924293873 +- 0.003100944948550174, residual RMS 0.048117445296309784 m)
# b_max_y = 0.005878356509386327 +- 0.004954392739232352 (bootstrap +- 0.01058177841892517) m (base 0.024367320387286548 +- 0.001086227291265392, residual RMS 0.04056931507184672 m)
# v_max = 2 (fixed) m/s. Other keys copied from the base box.
b_max_x: 0.012587436178130627          # m
b_max_y: 0.005878356509386327          # m
v_max: 2             # m/s
velocity_adaptive: true
x_half: 0.125            # m
y_outboard: 0.1        # m
y_inboard: 0.05         # m
z_min: -0.4             # m
z_max: -0.075             # m
