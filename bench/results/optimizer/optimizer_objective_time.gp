set terminal png size 800,600 noenhanced
set output 'bench/results/optimizer/optimizer_objective_time.png'
set logscale xy
set format y '%g'
set grid
set key bottom left
set title 'radiopt_bench optimizer: default scene, 2 thread(s)'
set xlabel 'optimiser time (s, set-up excluded, log)'
set ylabel '(f - f_final) / (f_0 - f_final)'
plot 'bench/results/optimizer/optimizer_default.dat' using 2:3 with linespoints pt 7 ps 0.5 title 'default', 'bench/results/optimizer/optimizer_clear.dat' using 2:3 with linespoints pt 7 ps 0.5 title 'clear', 'bench/results/optimizer/optimizer_private.dat' using 2:3 with linespoints pt 7 ps 0.5 title 'private', 'bench/results/optimizer/optimizer_emission_only.dat' using 2:3 with linespoints pt 7 ps 0.5 title 'emission_only'
