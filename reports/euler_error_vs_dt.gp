# `landkit euler-error` template: the convergence study of one plan (error_vs_dt.csv): largest
# knot error of the re-discretized plan against the step, forward Euler and RK4, log-log.
# Variables set before this template: title_text (with the fitted orders).
set datafile separator ','
set logscale xy
set grid
set key left top
set format y '%.0e'
set title title_text
set xlabel 'step / plan dt'
set ylabel 'max knot state error'
plot 'error_vs_dt.csv' u 1:2 skip 1 w lp t 'forward Euler', \
     '' u 1:3 skip 1 w lp t 'RK4', \
     '' u 1:4 skip 1 w l dt 2 t 'slope 1'
