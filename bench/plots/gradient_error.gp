# radiopt_bench gradient suite: the gradient's error against the time of one
# gradient evaluation, per influence tolerance.
#
#   gnuplot -e "dat0='out/gradient_x0.dat'; dat1='out/gradient_x1.dat'; \
#               png='out/gradient_error.png'; reference='1e-12'" bench/plots/gradient_error.gp
#
# Each file (x0 = the initial design, x1 = the dimmed second point):
#   gradient_s  error_vs_tightest  error_vs_central_differences  influence_tolerance
# (NaN where a value is missing or an exact 0 that a log axis cannot show).
set terminal png size 800,600 noenhanced
set output png
set datafile missing 'NaN'
set logscale xy
set format y '%g'
set grid
set key top right
set title 'radiopt_bench gradient: default goals, labels = influence tolerance'
set xlabel 'time of one gradient evaluation (s, warm-started)'
set ylabel 'max relative error of the gradient'
plot dat0 using 1:2 with linespoints pt 7 title sprintf('x0 vs tol %s', reference), \
     dat1 using 1:2 with linespoints pt 7 title sprintf('x1 vs tol %s', reference), \
     dat1 using 1:3:(sprintf('%g', $4)) with labels offset 0,1 notitle, \
     dat0 using 1:3 with linespoints pt 5 title 'x0 vs central differences', \
     dat1 using 1:3 with linespoints pt 5 title 'x1 vs central differences'
