set terminal png size 800,600 noenhanced
set output 'bench/results/splash2_room.png'
set datafile missing 'NaN'
set logscale xy
set grid
set key top right
set title 'radiopt_bench: splash2_room (labels: BF threshold)'
set xlabel 'total time (s), 1 thread(s)'
set ylabel 'relative L1 error'
plot 'bench/results/splash2_room.dat' using 1:2 with linespoints title 'radiopt vs own converged', '' using 1:2:(sprintf('%g', $3)) with labels offset 1,1 notitle, 'bench/results/splash2_room.dat' using 1:4 with linespoints title 'radiopt vs SPLASH-2 reference', 'bench/results/splash2_room_peer.dat' using 1:2 with linespoints title 'SPLASH-2 vs its reference (its README)', '' using 1:2:(sprintf('%g', $3)) with labels offset 1,-1 notitle
