# radiopt_bench optimizer suite: each run's relative objective gap
# (f_k - f_final) / (f_0 - f_final) against optimiser time or BFGS iteration.
#
#   gnuplot -e "files='out/optimizer_default.dat out/optimizer_clear.dat'; \
#               names='default clear'; axis='time'; png='out/optimizer_objective_time.png'; \
#               threads=2" bench/plots/optimizer_objective.gp
#
# Each file: iteration  time_s  gap. `files` and `names` are space-separated
# word lists of the same length (so paths must not contain spaces);
# axis is 'time' (log-log) or 'iteration' (log y).
on_time = axis eq 'time'
set terminal png size 800,600 noenhanced
set output png
if (on_time) { set logscale xy } else { set logscale y }
set format y '%g'
set grid
if (on_time) { set key bottom left } else { set key top right }
set title sprintf('radiopt_bench optimizer: default scene, %d thread(s)', threads)
set xlabel (on_time ? 'optimiser time (s, set-up excluded, log)' : 'BFGS iteration')
set ylabel '(f - f_final) / (f_0 - f_final)'
plot for [i=1:words(files)] word(files, i) using (on_time ? $2 : $1):3 \
     with linespoints pt 7 ps 0.5 title word(names, i)
