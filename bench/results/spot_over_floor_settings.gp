set terminal png size 1000,760 noenhanced
set output 'bench/results/spot_over_floor_settings.png'
set multiplot layout 2,2 title 'radiopt_bench: spot_over_floor, error against the closed form'
set logscale xy
set grid
unset key
set xlabel 'total time (s), 1 thread(s)'
set ylabel 'relative L1 error'
set title 'bf_threshold'
plot 'bench/results/spot_over_floor_bf_threshold.dat' using 1:2 with linespoints pt 7, '' using 1:2:(sprintf('%g', $3)) with labels offset 1,1
set title 'min_element_area'
plot 'bench/results/spot_over_floor_min_element_area.dat' using 1:2 with linespoints pt 7, '' using 1:2:(sprintf('%g', $3)) with labels offset 1,1
set title 'visibility_samples'
plot 'bench/results/spot_over_floor_visibility_samples.dat' using 1:2 with linespoints pt 7, '' using 1:2:(sprintf('%g', $3)) with labels offset 1,1
set title 'solver_tolerance'
plot 'bench/results/spot_over_floor_solver_tolerance.dat' using 1:2 with linespoints pt 7, '' using 1:2:(sprintf('%g', $3)) with labels offset 1,1
unset multiplot
