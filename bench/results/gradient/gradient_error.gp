set terminal png size 800,600 noenhanced
set output 'bench/results/gradient/gradient_error.png'
set datafile missing 'NaN'
set logscale xy
set format y '%g'
set grid
set key top right
set title 'radiopt_bench gradient: default goals, labels = influence tolerance'
set xlabel 'time of one gradient evaluation (s, warm-started)'
set ylabel 'max relative error of the gradient'
plot 'bench/results/gradient/gradient_x0.dat' using 1:2 with linespoints pt 7 title 'x0 vs tol 1e-12', 'bench/results/gradient/gradient_x1.dat' using 1:2 with linespoints pt 7 title 'x1 vs tol 1e-12', 'bench/results/gradient/gradient_x1.dat' using 1:3:(sprintf('%g', $4)) with labels offset 0,1 notitle, 'bench/results/gradient/gradient_x0.dat' using 1:3 with linespoints pt 5 title 'x0 vs central differences', 'bench/results/gradient/gradient_x1.dat' using 1:3 with linespoints pt 5 title 'x1 vs central differences'
