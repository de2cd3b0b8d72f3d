# radiopt_bench: one panel per swept setting of one scene, error against total time.
#
#   gnuplot -e "prefix='out/room'; panels='bf_threshold visibility_samples'; \
#               png='out/room_settings.png'; scene='room'; threads=1; analytic=0" \
#           bench/plots/settings.gp
#
# Reads PREFIX_<setting>.dat per word of `panels`: total_s  error  setting_value
# (errors of exactly 0 are written as 1e-12, the floor of the log axis).
# analytic=1: the error is against a closed form, else against the swept
# setting made finer (self-converged).
n = words(panels)
rows = (n + 1) / 2
columns = n < 2 ? n : 2
set terminal png size 1000,380*rows noenhanced
set output png
set multiplot layout rows,columns title sprintf('radiopt_bench: %s, error against %s', scene, \
    analytic ? 'the closed form' : 'the swept setting made finer (self-converged)')
set logscale xy
set grid
unset key
set xlabel sprintf('total time (s), %d thread(s)', threads)
set ylabel 'relative L1 error'
do for [p in panels] {
  set title p
  plot sprintf('%s_%s.dat', prefix, p) using 1:2 with linespoints pt 7, \
       '' using 1:2:(sprintf('%g', $3)) with labels offset 1,1
}
unset multiplot
