# `landkit drop` template: joint torques per leg, desired (the motor board's command, thin
# dashed) and applied (after the actuator model: clamp and torque-speed limit, solid), with the
# board's torque limits as black dashed lines.
# Variables set before this template:
#   data         time-series CSV (timeseries.csv)
#   tau_lim_abad, tau_lim_hip, tau_lim_knee   N m, joint torque limits
#   title_text   run description
set datafile separator ','
set datafile columnheaders
set multiplot layout 2,2 title title_text noenhanced
set grid
set key top right
set xlabel 't [s]'
set ylabel 'tau [N m]'
tau_max = tau_lim_abad > tau_lim_hip ? tau_lim_abad : tau_lim_hip
tau_max = tau_max > tau_lim_knee ? tau_max : tau_lim_knee
set yrange [-1.25 * tau_max : 1.25 * tau_max]
legs = 'fr fl hr hl'
names = 'FR FL HR HL'
do for [i=1:4] {
  leg = word(legs, i)
  set title word(names, i).' joint torques (desired dashed, applied solid)'
  plot data using 't':(column(leg.'_tau_cmd_abad')) with lines dt 3 lw 1 lc rgb '#d62728' title 'abad des', \
       '' using 't':(column(leg.'_tau_abad')) with lines lw 1.5 lc rgb '#d62728' title 'abad', \
       '' using 't':(column(leg.'_tau_cmd_hip')) with lines dt 3 lw 1 lc rgb '#2ca02c' title 'hip des', \
       '' using 't':(column(leg.'_tau_hip')) with lines lw 1.5 lc rgb '#2ca02c' title 'hip', \
       '' using 't':(column(leg.'_tau_cmd_knee')) with lines dt 3 lw 1 lc rgb '#1f77b4' title 'knee des', \
       '' using 't':(column(leg.'_tau_knee')) with lines lw 1.5 lc rgb '#1f77b4' title 'knee', \
       tau_lim_abad with lines dt 2 lw 1.5 lc rgb 'black' title 'abad limit', \
       -tau_lim_abad with lines dt 2 lw 1.5 lc rgb 'black' notitle, \
       tau_lim_hip with lines dt 5 lw 1.5 lc rgb 'black' title 'hip limit', \
       -tau_lim_hip with lines dt 5 lw 1.5 lc rgb 'black' notitle, \
       tau_lim_knee with lines dt 4 lw 1.5 lc rgb 'black' title 'knee limit', \
       -tau_lim_knee with lines dt 4 lw 1.5 lc rgb 'black' notitle
}
unset multiplot
