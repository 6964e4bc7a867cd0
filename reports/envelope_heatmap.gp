# `landkit envelope` template: a 2-D grid of drops coloured by outcome class (one plot per
# controller). Success is green, so the success boundary is the edge of the green region.
# Rendered into the run directory as heatmap_<controller>.gp; re-render there with gnuplot.
# Variables set before this template:
#   data                      heatmap_<controller>.csv: x value, y value, outcome_id
#   title_text, xlabel_text, ylabel_text
#   dx, dy                    grid spacing; xmin, xmax, ymin, ymax the plotted extent
# outcome_id: 0 success, 1 body_contact, 2 knee_contact, 3 tipped, 4 not_settled, 5 slipped,
# 6 no_plan, 7 diverged.
set datafile separator ','
set datafile columnheaders
set title title_text noenhanced
set xlabel xlabel_text noenhanced
set ylabel ylabel_text noenhanced
set xrange [xmin:xmax]
set yrange [ymin:ymax]
set cbrange [-0.5:7.5]
set palette maxcolors 8
set palette defined (0 '#2ca02c', 1 '#d62728', 2 '#ff7f0e', 3 '#9467bd', 4 '#bcbd22', 5 '#17becf', 6 '#7f7f7f', 7 '#000000')
set cbtics ('success' 0, 'body_contact' 1, 'knee_contact' 2, 'tipped' 3, 'not_settled' 4, 'slipped' 5, 'no_plan' 6, 'diverged' 7)
set style fill solid 1.0 noborder
set rmargin 18
plot data using 1:2:(dx/2):(dy/2):3 with boxxyerror fc palette notitle
