# `landkit euler-error` template: one plan's knot errors against time (error_vs_t.csv), the
# orientation error left and the position error right, for every rollout of the plan.
# Variables set before this template: title_text.
set datafile separator ','
set key autotitle columnhead left top opaque box font ',8'
set grid
set multiplot layout 1,2 title sprintf('SRBM %s: true dynamics vs plan knots', title_text)
set xlabel 't [s]'
set ylabel 'orientation error [rad]'
plot 'error_vs_t.csv' u 1:3 w lp t 'SRBM one interval (Euler local)', \
     '' u 1:5 w lp t 'SRBM continuous, open loop', \
     '' u 1:7 w lp t 'SRBM linear inputs, open loop', \
     '' u 1:9 w lp t 'full plant, open loop', \
     '' u 1:11 w lp t 'full plant one interval', \
     '' u 1:13 w lp t 'full plant, forces at plan footholds'
set ylabel 'position error [m]'
plot 'error_vs_t.csv' u 1:2 w lp t 'SRBM one interval (Euler local)', \
     '' u 1:4 w lp t 'SRBM continuous, open loop', \
     '' u 1:6 w lp t 'SRBM linear inputs, open loop', \
     '' u 1:8 w lp t 'full plant, open loop', \
     '' u 1:10 w lp t 'full plant one interval', \
     '' u 1:12 w lp t 'full plant, forces at plan footholds'
unset multiplot
