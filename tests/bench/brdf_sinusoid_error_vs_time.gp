# Accuracy of the sinusoid model of C4 App. B against bsdfgen GS, against
# time (docs/benchmarks/brdf.dat, written by scripts/bench_report.py from
# bench_brdf's BM_SinusoidAccuracy* rows). Columns: name real_time (ms)
# l1_all l1_unmasked. Both curves are measured against one GS slice of 2^23
# paths on the smiley's mesh (A = 9, 150 x 50 um, theta_i = 30, phi_i = 90).
set terminal pngcairo size 800,500 font "sans,11" noenhanced
set output "brdf_sinusoid_error_vs_time.png"
set title "Sinusoid BRDF (C4 App. B) vs bsdfgen GS on the smiley's mesh, 33x33 bins"
set xlabel "seconds per slice (2-core machine, shared)"
set ylabel "relative L1 against GS with 2^23 paths"
set logscale xy
set grid
set key bottom left
plot "< grep 'BM_SinusoidAccuracyModel' brdf.dat" using ($2/1000):4 with linespoints lw 2 pt 7 lc rgb "#0072b2" title "model, unmasked bins", \
     "< grep 'BM_SinusoidAccuracyModel' brdf.dat" using ($2/1000):3 with linespoints lw 2 pt 5 lc rgb "#56b4e9" title "model, all bins (App. B masking)", \
     "< grep 'BM_SinusoidAccuracyMeshGS' brdf.dat" using ($2/1000):4 with linespoints lw 2 pt 7 lc rgb "#d55e00" title "bsdfgen GS, unmasked bins", \
     "< grep 'BM_SinusoidAccuracyMeshGS' brdf.dat" using ($2/1000):3 with linespoints lw 2 pt 5 lc rgb "#e69f00" title "bsdfgen GS, all bins"
