# `landkit log analyze` template: estimated joint torques (tau_est) per joint type against the
# torque limits of the robot model.
# Variables: data, t_touchdown, title_text (see log_body.gp), tau_lim_abad, tau_lim_hip,
# tau_lim_knee (N m).
set datafile separator ','
set datafile columnheaders
set multiplot layout 3,1 title title_text noenhanced
set grid
set key outside right top
set xlabel 't [s]'
set ylabel 'tau [N m]'
set arrow 1 from t_touchdown, graph 0 to t_touchdown, graph 1 nohead dt 3 lc rgb 'gray40'
do for [j in 'abad hip knee'] {
  lim = (j eq 'abad') ? tau_lim_abad : ((j eq 'hip') ? tau_lim_hip : tau_lim_knee)
  set title 'tau_est, '.j
  plot data using 't':'tau_est_fr_'.j with lines lw 1.5 lc rgb '#1f77b4' title 'FR', \
       '' using 't':'tau_est_fl_'.j with lines lw 1.5 lc rgb '#ff7f0e' title 'FL', \
       '' using 't':'tau_est_hr_'.j with lines lw 1.5 lc rgb '#2ca02c' title 'HR', \
       '' using 't':'tau_est_hl_'.j with lines lw 1.5 lc rgb '#d62728' title 'HL', \
       lim with lines dt 2 lw 1.5 lc rgb 'black' title 'limit', \
       -lim with lines dt 2 lw 1.5 lc rgb 'black' notitle
}
unset multiplot
