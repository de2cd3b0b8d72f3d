# radiopt_bench scaling suite: time and links against input triangles,
# log-log, with the cluster hierarchy and without; the titles carry each
# series' fitted exponent (least squares on log-log, bench.json scaling.fits).
#
#   gnuplot -e "data='out/scaling.dat'; png='out/scaling.png'; time_fit_on='n^1.05'; \
#               time_fit_off='n^2.1'; links_fit_on='n^1.02'; links_fit_off='n^1.9'; \
#               threads=1" bench/plots/scaling.gp
#
# data columns: triangles  clustered_total_s  clustered_links
#               unclustered_total_s  unclustered_links   (NaN: no finished run)
set terminal png size 1200,500 noenhanced
set output png
set datafile missing 'NaN'
set multiplot layout 1,2 title sprintf('radiopt_bench scaling: procedural buildings, %d thread(s)', threads)
set logscale xy
set format x '%g'
set format y '%g'
set grid
set key top left
set xlabel 'input triangles'
set ylabel 'total solve time (s)'
set title 'time'
plot data using 1:2 with linespoints pt 7 title sprintf('clustering (%s)', time_fit_on), \
     data using 1:4 with linespoints pt 5 title sprintf('unclustered (%s)', time_fit_off)
set ylabel 'links'
set title 'links'
plot data using 1:3 with linespoints pt 7 title sprintf('clustering (%s)', links_fit_on), \
     data using 1:5 with linespoints pt 5 title sprintf('unclustered (%s)', links_fit_off)
unset multiplot
