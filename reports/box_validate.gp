# `landkit box-validate` template: per box, the convergence rates with their 95 % Wilson
# intervals (summary.csv), and the iterations and CPU time of every solve (by_condition.csv).
# Variables set before this template: title_text, boxes (number of boxes), box_names
# (space-separated, in the order of summary.csv's rows).
set datafile separator ','
set datafile columnheaders
set multiplot layout 1,3 title title_text
set grid y
set xrange [-0.6:boxes - 0.4]
set title 'convergence (95% Wilson CI)'
set yrange [0:1.05]
set ylabel 'rate'
set key below horizontal
set style fill solid 0.4
set boxwidth 0.35
plot 'summary.csv' using ($0-0.18):'converged_rate' with boxes lc rgb '#1f77b4' title 'converged', \
     '' using ($0-0.18):'converged_rate':'converged_lo':'converged_hi' with yerrorbars lc rgb 'black' pt 0 notitle, \
     '' using ($0+0.18):'ok_rate' with boxes lc rgb '#2ca02c' title 'converged + checker clean', \
     '' using ($0+0.18):'ok_rate':'ok_lo':'ok_hi' with yerrorbars lc rgb 'black' pt 0 notitle, \
     '' using 0:(NaN):xtic(1) notitle
set style data boxplot
set style boxplot outliers pointtype 7
set boxwidth 0.5
unset key
set xtics ()
do for [b=1:boxes] { set xtics add (word(box_names, b) b - 1) }
set title 'iterations (all solves)'
set yrange [0:*]
set ylabel 'iterations'
plot for [b=1:boxes] 'by_condition.csv' using (b - 1):(column('iterations_'.word(box_names, b)))
set title 'CPU time per solve (all solves)'
set logscale y
set yrange [*:*]
set ylabel 'CPU time [s]'
plot for [b=1:boxes] 'by_condition.csv' using (b - 1):(column('cpu_time_'.word(box_names, b)))
unset multiplot
