# `landkit train-warmstart` template: training and validation loss (MSE of the normalized
# outputs) per epoch, log scale, with the kept (best validation) epoch marked.
# Variables set before this template: best_epoch. Data: loss.csv.
set datafile separator ','
set datafile columnheaders
set grid
set logscale y
set format y '%g'
set key top right
set xlabel 'epoch'
set ylabel 'MSE (normalized outputs)'
set title 'warm-start network: loss per epoch'
set arrow from best_epoch, graph 0 to best_epoch, graph 1 nohead dt 2 lc rgb 'black'
plot 'loss.csv' using 'epoch':'train_loss' with lines lw 2 lc rgb '#1f77b4' title 'train', \
     'loss.csv' using 'epoch':'validation_loss' with lines lw 2 lc rgb '#d62728' title 'validation'
