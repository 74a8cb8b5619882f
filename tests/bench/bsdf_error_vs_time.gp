# Error against time of one BSDF slice (docs/benchmarks/bsdf.dat, written by
# scripts/bench_report.py from bench_bsdf's BM_ErrorVsTime rows).
# Columns: name real_time binwise_rms_error bright_bins rays_per_s rays_per_sample
#          relative_rms_error samples samples_per_s seconds triangles
set terminal pngcairo size 800,500 font "sans,11" noenhanced
set output "bsdf_error_vs_time.png"
set title "BSDF slice (HEMISPHERES glass, GM, 30 deg, 64x64 bins): error against time"
set xlabel "seconds per slice (2-core machine)"
set ylabel "error against a 100x longer run"
set logscale xy
set grid
set key bottom left
set fit quiet
set fit logfile "/dev/null"
f(x) = a / sqrt(x)
a = 0.05
fit f(x) "< grep 'BM_ErrorVsTime.*backend:0' bsdf.dat" using 10:3 via a
plot "< grep 'BM_ErrorVsTime.*backend:0' bsdf.dat" using 10:3 with linespoints lw 2 pt 7 lc rgb "#0072b2" title "bin-wise relative RMS (99% of the energy), Embree", \
     "< grep 'BM_ErrorVsTime.*backend:1' bsdf.dat" using 10:3 with linespoints lw 2 pt 5 lc rgb "#d55e00" title "bin-wise relative RMS, OpenCL (PoCL)", \
     "< grep 'BM_ErrorVsTime.*backend:0' bsdf.dat" using 10:7 with linespoints lw 1 dt 3 pt 7 lc rgb "#0072b2" title "relative L2 (peak-dominated), Embree", \
     "< grep 'BM_ErrorVsTime.*backend:1' bsdf.dat" using 10:7 with linespoints lw 1 dt 3 pt 5 lc rgb "#d55e00" title "relative L2, OpenCL", \
     f(x) with lines dt 2 lc rgb "#888888" title "1/sqrt(time) through Embree bin-wise"
