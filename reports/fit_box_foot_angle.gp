# `landkit fit-box` template: touchdown foot angle vs COM velocity angle with the fitted lines.
# Variables set before this template: slope_front, offset_front, slope_hind, offset_hind (rad).
# Data: foot_angle.csv (columns leg, pair (0 front, 1 hind), velocity_angle_x, observed, ...).
set datafile separator ','
set datafile columnheaders
set grid
set key top left
set xlabel 'velocity angle atan(v_x / v_z) [rad]'
set ylabel 'foot angle atan(p_{rel,x} / p_{rel,z}) [rad]'
set title 'Touchdown foot angle vs velocity angle'
plot 'foot_angle.csv' using 'velocity_angle_x':((column('pair') == 0) ? column('observed') : NaN) \
       with points pt 7 ps 0.8 lc rgb '#1f77b4' title 'front legs', \
     'foot_angle.csv' using 'velocity_angle_x':((column('pair') == 1) ? column('observed') : NaN) \
       with points pt 5 ps 0.8 lc rgb '#d62728' title 'hind legs', \
     slope_front * x + offset_front with lines lw 2 lc rgb '#1f77b4' title 'fit front', \
     slope_hind * x + offset_hind with lines lw 2 lc rgb '#d62728' title 'fit hind'
