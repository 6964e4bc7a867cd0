# `landkit log analyze` template: desired vs estimated body height and velocity through the
# landing (the layout of the paper's hardware figure: p*, v* of the plan against p, v of the
# state estimate). Rendered by `landkit log analyze`, which writes body.gp = terminal lines +
# these variables + this template into the run directory; re-render there with `gnuplot body.gp`.
# Variables set before this template:
#   data         landing.csv (one row per leg_control_data event), first column t
#   plan_data    plan_tracking.csv (desired values at the plan's knots), read if has_plan = 1
#   has_plan     1 when a plan (--plan knots.csv) was compared
#   t_touchdown  s, the detected touchdown
#   title_text   run description
set datafile separator ','
set datafile columnheaders
set multiplot layout 2,1 title title_text noenhanced
set grid
set key outside right top
set xlabel 't [s]'
set arrow 1 from t_touchdown, graph 0 to t_touchdown, graph 1 nohead dt 3 lc rgb 'gray40'
set ylabel 'z [m]'
set title 'Body height'
if (has_plan) {
  plot data using 't':'height_above_feet' with lines lw 2 lc rgb '#1f77b4' title 'z above the feet', \
       '' using 't':'pz_est' with lines lw 1.5 lc rgb '#17becf' title 'z estimate', \
       plan_data using 't':'z_des' with linespoints lw 2 dt 2 pt 7 ps 0.6 lc rgb 'black' title 'z* (plan)'
} else {
  plot data using 't':'height_above_feet' with lines lw 2 lc rgb '#1f77b4' title 'z above the feet', \
       '' using 't':'pz_est' with lines lw 1.5 lc rgb '#17becf' title 'z estimate'
}
set ylabel 'v [m/s]'
set title 'Body velocity (world)'
if (has_plan) {
  plot data using 't':'vx' with lines lw 2 lc rgb '#d62728' title 'v_x', \
       '' using 't':'vz' with lines lw 2 lc rgb '#2ca02c' title 'v_z', \
       plan_data using 't':'vx_des' with linespoints lw 2 dt 2 pt 7 ps 0.6 lc rgb '#d62728' title 'v_x* (plan)', \
       plan_data using 't':'vz_des' with linespoints lw 2 dt 2 pt 7 ps 0.6 lc rgb '#2ca02c' title 'v_z* (plan)'
} else {
  plot data using 't':'vx' with lines lw 2 lc rgb '#d62728' title 'v_x', \
       '' using 't':'vy' with lines lw 2 lc rgb '#9467bd' title 'v_y', \
       '' using 't':'vz' with lines lw 2 lc rgb '#2ca02c' title 'v_z'
}
unset multiplot
