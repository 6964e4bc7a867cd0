# `landkit fit-box` template: residuals (model - data) of the three fits.
# Data: foot_angle.csv, box_x.csv, box_y.csv (columns speed, velocity_angle_x, residual, ...).
set datafile separator ','
set datafile columnheaders
set multiplot layout 3,1
set grid
set key off
set title 'Foot angle fit residuals'
set xlabel 'velocity angle [rad]'
set ylabel 'rad'
plot 'foot_angle.csv' using 'velocity_angle_x':'residual' with points pt 7 ps 0.6 lc rgb '#1f77b4'
set title 'Box x fit residuals (|p_{rel,x}|)'
set xlabel '|v_x| [m/s]'
set ylabel 'm'
plot 'box_x.csv' using 'speed':'residual' with points pt 7 ps 0.6 lc rgb '#2ca02c'
set title 'Box y fit residuals (outboard p_{rel,y})'
set xlabel '|v_y| [m/s]'
plot 'box_y.csv' using 'speed':'residual' with points pt 7 ps 0.6 lc rgb '#9467bd'
unset multiplot
