# `landkit fit-box` template: box widening b(|v|) fitted vs hand-tuned, with the foot reach data
# shifted by the fitted base (so data and b(v) share an axis).
# Variables set before this template: base_x, base_y (m). Data: box_curves.csv, box_x.csv, box_y.csv.
set datafile separator ','
set datafile columnheaders
set multiplot layout 1,2
set grid
set key top left
set xlabel '|v| [m/s]'
set ylabel 'b [m]'
set title 'x widening'
plot 'box_curves.csv' using 'speed':'b_x_fitted' with lines lw 2 lc rgb '#2ca02c' title 'fitted', \
     'box_curves.csv' using 'speed':'b_x_hand' with lines lw 2 dt 2 lc rgb 'black' title 'hand-tuned', \
     'box_x.csv' using 'speed':(column('observed') - base_x) with points pt 7 ps 0.5 lc rgb '#2ca02c' title 'reach - base'
set title 'y widening (outboard)'
plot 'box_curves.csv' using 'speed':'b_y_fitted' with lines lw 2 lc rgb '#9467bd' title 'fitted', \
     'box_curves.csv' using 'speed':'b_y_hand' with lines lw 2 dt 2 lc rgb 'black' title 'hand-tuned', \
     'box_y.csv' using 'speed':(column('observed') - base_y) with points pt 7 ps 0.5 lc rgb '#9467bd' title 'reach - base'
unset multiplot
