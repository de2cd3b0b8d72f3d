# Written by radiopt_bench: the data and labels of scaling.png,
# drawn by the script loaded below.
data = '/tmp/scaling1/scaling.dat'
png = '/tmp/scaling1/scaling.png'
time_fit_on = 'n^1.63'
time_fit_off = 'n^1.78'
links_fit_on = 'n^1.32'
links_fit_off = 'n^1.39'
threads = 1
load '/work/wt_integ/testdata/../bench/plots/scaling.gp'
