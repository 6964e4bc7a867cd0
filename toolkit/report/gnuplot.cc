#include "toolkit/report/gnuplot.h"
