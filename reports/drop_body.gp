# `landkit drop` template: body height and orientation vs time (the paper's Fig. style).
# Rendered by `landkit drop`, which writes body.gp = terminal lines + these variables + this
# template into the run directory; re-render there with `gnuplot body.gp`.
# Variables set before this template:
#   data            time-series CSV (timeseries.csv), first column t
#   nominal_height  m, B-origin height the outcome classifier expects at rest
#   tip_angle       rad, |roll| / |pitch| beyond which a run is classified `tipped`
#   title_text      run description
set datafile separator ','
set datafile columnheaders
set multiplot layout 2,1 title title_text noenhanced
set grid
set key outside right top
set xlabel 't [s]'
set ylabel 'z [m]'
set title 'Body (trunk COM) height'
plot data using 't':'pz' with lines lw 2 lc rgb '#1f77b4' title 'z', \
     nominal_height with lines dt 2 lw 1.5 lc rgb 'black' title 'nominal'
set ylabel 'angle [rad]'
set title 'Body orientation (ZYX)'
plot data using 't':'roll' with lines lw 2 lc rgb '#d62728' title 'roll', \
     '' using 't':'pitch' with lines lw 2 lc rgb '#2ca02c' title 'pitch', \
     '' using 't':'yaw' with lines lw 2 lc rgb '#9467bd' title 'yaw', \
     tip_angle with lines dt 2 lw 1.5 lc rgb 'black' title 'tip limit', \
     -tip_angle with lines dt 2 lw 1.5 lc rgb 'black' notitle
unset multiplot
