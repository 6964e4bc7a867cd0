# `landkit euler-error` template: histogram of the final orientation error of the continuous
# SRBM open-loop rollout (final_error_hist.csv), one bar series per transcription, side by side.
# Variables set before this template: bin_width (rad), series (number of transcriptions),
# series_names (space-separated names, in the CSV's column order).
set datafile separator ','
set style data histograms
set style fill solid 0.6
set key autotitle columnhead
set grid
bar = 0.9 * bin_width / series
set boxwidth bar
set title 'final orientation error, continuous SRBM open loop vs plan'
set xlabel 'angle of R_plan^T R_true at t_N [rad]'
set ylabel 'plans'
plot for [j=1:series] 'final_error_hist.csv' u ($1 + (j - 1 - 0.5 * (series - 1)) * bar):(column(j + 1)) \
     w boxes t word(series_names, j)
