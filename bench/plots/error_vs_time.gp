# radiopt_bench: error against total time over one scene's BF-threshold sweep.
#
#   gnuplot -e "data='out/room.dat'; png='out/room.png'; scene='room'; threads=1; \
#               peer=0; peer_data=''" bench/plots/error_vs_time.gp
#
# data:      total_s  error  bf_threshold  peer_error_rgb (NaN when no peer)
# peer_data: time_s  error  bf_epsilon (the SPLASH-2 README's own rows; '' for none)
# peer=1 also draws radiopt against the peer's reference (column 4 of data).
set terminal png size 800,600 noenhanced
set output png
set datafile missing 'NaN'
set logscale xy
set grid
set key top right
set title sprintf('radiopt_bench: %s (labels: BF threshold)', scene)
set xlabel sprintf('total time (s), %d thread(s)', threads)
set ylabel 'relative L1 error'
if (!peer) {
  plot data using 1:2 with linespoints title 'radiopt vs reference', \
       '' using 1:2:(sprintf('%g', $3)) with labels offset 1,1 notitle
} else {
  if (strlen(peer_data) == 0) {
    plot data using 1:2 with linespoints title 'radiopt vs own converged', \
         '' using 1:2:(sprintf('%g', $3)) with labels offset 1,1 notitle, \
         data using 1:4 with linespoints title 'radiopt vs SPLASH-2 reference'
  } else {
    plot data using 1:2 with linespoints title 'radiopt vs own converged', \
         '' using 1:2:(sprintf('%g', $3)) with labels offset 1,1 notitle, \
         data using 1:4 with linespoints title 'radiopt vs SPLASH-2 reference', \
         peer_data using 1:2 with linespoints title 'SPLASH-2 vs its reference (its README)', \
         '' using 1:2:(sprintf('%g', $3)) with labels offset 1,-1 notitle
  }
}
