# `landkit envelope` template: success rate against one sweep axis, one curve per controller,
# with 95 % Wilson intervals as error bars. Rendered into the run directory as curve_<axis>.gp
# (terminal lines + the variables below + this template); re-render there with gnuplot.
# Variables set before this template:
#   data          curve_<axis>.csv: value, then per controller <c>_rate, <c>_lo, <c>_hi, <c>_drops
#   title_text    sweep description
#   xlabel_text   the axis
#   series        "name column name column ...": each controller and the column of its _rate
#   claim_bounds  "lo hi lo hi ...": claimed ranges on this axis (dashed vertical lines), or ''
set datafile separator ','
set datafile columnheaders
set title title_text noenhanced
set xlabel xlabel_text noenhanced
set ylabel 'success rate (95 % Wilson interval)'
set yrange [-0.05:1.05]
set grid
set offsets graph 0.03, graph 0.03, 0, 0
set key outside right top
if (!exists('claim_bounds')) claim_bounds = ''
n = words(series) / 2
do for [i=1:words(claim_bounds)] {
  set arrow from word(claim_bounds, i)+0, graph 0 to word(claim_bounds, i)+0, graph 1 nohead dt 2 lw 1.5 lc rgb 'black'
}
if (words(claim_bounds) > 0) set label 'claimed range: dashed' at graph 0.02, graph 0.96
plot for [i=1:n] data using 1:(column(word(series, 2*i)+0)):(column(word(series, 2*i)+1)):(column(word(series, 2*i)+2)) \
       with yerrorlines lw 2 pt 7 title word(series, 2*i-1)
