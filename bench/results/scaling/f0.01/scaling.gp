# Written by radiopt_bench: the data and labels of scaling.png,
# drawn by the script loaded below.
data = 'bench/results/scaling/f0.01/scaling.dat'
png = 'bench/results/scaling/f0.01/scaling.png'
time_fit_on = 'n^1.06'
time_fit_off = 'no fit'
links_fit_on = 'n^0.794'
links_fit_off = 'no fit'
threads = 2
load '/work/main/testdata/../bench/plots/scaling.gp'
