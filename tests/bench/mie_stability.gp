# Recovery error of a two-type fit (reduced fat milk, C2 Table 3) against the
# noise of the spectrum, over 100 random initial guesses per noise level:
# Ceres with 8 starts against one Nelder-Mead start from the same guess
# (docs/benchmarks/mie.dat, written by scripts/bench_report.py).
# Columns: name real_time kernel_ms median_error minima noise p90_error
#          radii_casein radii_fat recovered_10pct rms_rel terms
set terminal pngcairo size 1000,540 font "sans,11" noenhanced
set output "mie_stability.png"
set title "Fit stability, reduced fat milk (C2 Table 3): medians over 100 random initial guesses\n(C2 recipe: known v, cv >= 0.3)"
set xlabel "relative noise of the mu's spectrum (%)"
set ylabel "recovery error: RMS of ln(fitted/true) over the free parameters"
set grid
set key outside right top
set yrange [0:*]
# BM_Stability/<0 ceres|1 nelder-mead>/<noise permille>/<0 all free|1 C2 recipe>
plot "< grep -E 'BM_Stability/0/[0-9]+/0' mie.dat" using ($6*100):4 with linespoints lw 2 pt 7 lc rgb "#0072b2" title "Ceres, 8 starts, all free", \
     "< grep -E 'BM_Stability/1/[0-9]+/0' mie.dat" using ($6*100):4 with linespoints lw 2 pt 5 lc rgb "#d55e00" title "Nelder-Mead, 1 start, all free", \
     "< grep -E 'BM_Stability/0/[0-9]+/1' mie.dat" using ($6*100):4 with linespoints lw 2 dt 2 pt 7 lc rgb "#009e73" title "Ceres, 8 starts, C2 recipe", \
     "< grep -E 'BM_Stability/1/[0-9]+/1' mie.dat" using ($6*100):4 with linespoints lw 2 dt 2 pt 5 lc rgb "#e69f00" title "Nelder-Mead, 1 start, C2 recipe", \
     "< grep -E 'BM_Stability/0/[0-9]+/0' mie.dat" using ($6*100):7 with points pt 6 lc rgb "#0072b2" title "(open: 90th percentiles)", \
     "< grep -E 'BM_Stability/1/[0-9]+/0' mie.dat" using ($6*100):7 with points pt 4 lc rgb "#d55e00" notitle, \
     "< grep -E 'BM_Stability/0/[0-9]+/1' mie.dat" using ($6*100):7 with points pt 6 lc rgb "#009e73" notitle, \
     "< grep -E 'BM_Stability/1/[0-9]+/1' mie.dat" using ($6*100):7 with points pt 4 lc rgb "#e69f00" notitle
