set terminal png size 800,600 noenhanced
set output 'bench/results/conference_room.png'
set datafile missing 'NaN'
set logscale xy
set grid
set key top right
set title 'radiopt_bench: conference_room (labels: BF threshold)'
set xlabel 'total time (s), 1 thread(s)'
set ylabel 'relative L1 error'
plot 'bench/results/conference_room.dat' using 1:2 with linespoints title 'radiopt vs reference', '' using 1:2:(sprintf('%g', $3)) with labels offset 1,1 notitle
