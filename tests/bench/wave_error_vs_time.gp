# Error against time of the wave-optics first bounce (docs/benchmarks/wave.dat,
# written by scripts/bench_report.py from bench_wave's rows).
# Columns: name real_time l1_error relative_l2_error samples samples_per_s
#          seconds triangles wave_monte_carlo
set terminal pngcairo size 900,420 font "sans,10" noenhanced
set output "wave_error_vs_time.png"
set multiplot layout 1,2
set logscale xy
set grid
set key top right
set xlabel "milliseconds per slice (2-core machine)"
set title "sinusoidal grating: L1 error of the order efficiencies"
set ylabel "L1 error against the quadrature reference"
plot "< grep 'BM_GratingErrorVsTime/integrator:0' wave.dat" using 2:3 with linespoints lw 2 pt 7 lc rgb "#0072b2" title "facet integral (1-4 directions a bin axis)", \
     "< grep 'BM_GratingErrorVsTime/integrator:1' wave.dat" using 2:3 with linespoints lw 2 pt 5 lc rgb "#d55e00" title "Monte Carlo (30-10000 samples a bin)"
set title "Gaussian rough mirror: relative L2 error of the slice"
set ylabel "relative L2 error against facet, 4x4 directions a bin"
plot "< grep 'BM_RoughErrorVsTime/integrator:0' wave.dat" using 2:4 with linespoints lw 2 pt 7 lc rgb "#0072b2" title "facet integral (1-3 directions a bin axis)", \
     "< grep 'BM_RoughErrorVsTime/integrator:1' wave.dat" using 2:4 with linespoints lw 2 pt 5 lc rgb "#d55e00" title "Monte Carlo (30-3000 samples a bin)"
unset multiplot
