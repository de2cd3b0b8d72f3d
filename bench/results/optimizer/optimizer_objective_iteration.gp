set terminal png size 800,600 noenhanced
set output 'bench/results/optimizer/optimizer_objective_iteration.png'
set logscale y
set format y '%g'
set grid
set key top right
set title 'radiopt_bench optimizer: default scene, 2 thread(s)'
set xlabel 'BFGS iteration'
set ylabel '(f - f_final) / (f_0 - f_final)'
plot 'bench/results/optimizer/optimizer_default.dat' using 1:3 with linespoints pt 7 ps 0.5 title 'default', 'bench/results/optimizer/optimizer_clear.dat' using 1:3 with linespoints pt 7 ps 0.5 title 'clear', 'bench/results/optimizer/optimizer_private.dat' using 1:3 with linespoints pt 7 ps 0.5 title 'private', 'bench/results/optimizer/optimizer_emission_only.dat' using 1:3 with linespoints pt 7 ps 0.5 title 'emission_only'
