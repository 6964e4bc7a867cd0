# `landkit drop` template: ground reaction force per leg, actual (solid) and desired (dashed,
# the landing controller's WBC command; absent for the PD baseline).
# Variables set before this template:
#   data         time-series CSV (timeseries.csv)
#   has_desired  1 if the run has desired forces (columns <leg>_force_des_*), else 0
#   grf_ymin, grf_ymax  y range, N. The touchdown step of a rigid contact carries the impact
#                as a one-step force spike (kN); the range is set from the 10 ms average so the
#                stance forces stay readable (the spike is clipped, see outcome.json for peaks).
#   title_text   run description
set datafile separator ','
set datafile columnheaders
set multiplot layout 2,2 title title_text noenhanced
set grid
set key top right
set xlabel 't [s]'
set ylabel 'f [N]'
set yrange [grf_ymin:grf_ymax]
legs = 'fr fl hr hl'
names = 'FR FL HR HL'
do for [i=1:4] {
  leg = word(legs, i)
  set title word(names, i).' ground reaction force (world)'
  if (has_desired) {
    plot data using 't':(column(leg.'_force_x')) with lines lw 1.5 lc rgb '#d62728' title 'f_x', \
         '' using 't':(column(leg.'_force_y')) with lines lw 1.5 lc rgb '#2ca02c' title 'f_y', \
         '' using 't':(column(leg.'_force_z')) with lines lw 2 lc rgb '#1f77b4' title 'f_z', \
         '' using 't':(column(leg.'_force_des_x')) with lines dt 2 lw 1.5 lc rgb '#d62728' title 'f_x des', \
         '' using 't':(column(leg.'_force_des_y')) with lines dt 2 lw 1.5 lc rgb '#2ca02c' title 'f_y des', \
         '' using 't':(column(leg.'_force_des_z')) with lines dt 2 lw 2 lc rgb '#1f77b4' title 'f_z des'
  } else {
    plot data using 't':(column(leg.'_force_x')) with lines lw 1.5 lc rgb '#d62728' title 'f_x', \
         '' using 't':(column(leg.'_force_y')) with lines lw 1.5 lc rgb '#2ca02c' title 'f_y', \
         '' using 't':(column(leg.'_force_z')) with lines lw 2 lc rgb '#1f77b4' title 'f_z'
  }
}
unset multiplot
