# `landkit log analyze` template: ground reaction forces estimated from tau_est through the leg
# Jacobians (f = -J^-T tau, world axes), per leg and summed, and the plan's total if compared.
# Variables: data, plan_data, has_plan, t_touchdown, title_text (see log_body.gp).
set datafile separator ','
set datafile columnheaders
set multiplot layout 2,1 title title_text noenhanced
set grid
set key outside right top
set xlabel 't [s]'
set arrow 1 from t_touchdown, graph 0 to t_touchdown, graph 1 nohead dt 3 lc rgb 'gray40'
set ylabel 'f_z [N]'
set title 'Vertical GRF per leg (from tau_est)'
plot data using 't':'fr_grf_z' with lines lw 1.5 lc rgb '#1f77b4' title 'FR', \
     '' using 't':'fl_grf_z' with lines lw 1.5 lc rgb '#ff7f0e' title 'FL', \
     '' using 't':'hr_grf_z' with lines lw 1.5 lc rgb '#2ca02c' title 'HR', \
     '' using 't':'hl_grf_z' with lines lw 1.5 lc rgb '#d62728' title 'HL'
set title 'Total vertical GRF'
if (has_plan) {
  plot data using 't':'grf_z_total' with lines lw 2 lc rgb '#1f77b4' title 'estimate', \
       plan_data using 't':'fz_des' with linespoints lw 2 dt 2 pt 7 ps 0.6 lc rgb 'black' title 'plan'
} else {
  plot data using 't':'grf_z_total' with lines lw 2 lc rgb '#1f77b4' title 'estimate'
}
unset multiplot
