# Error against time of the wave-optics first bounce (docs/benchmarks/wave.dat,
# written by scripts/bench_report.py from bench_wave's rows).
# Columns: name real_time, then the counters in the order of wave.dat's header
# (first_bounce_flux l1_error relative_l2_error samples samples_per_s seconds
# triangles wave_monte_carlo).
set terminal pngcairo size 1350,430 font "sans,10" noenhanced
set output "wave_error_vs_time.png"
set multiplot layout 1,3
set logscale xy
set grid
set key top right font ",8"
set format y "%.0e"
set format x "%g"
set xlabel "milliseconds per slice (2-core machine)"
set title "sinusoidal grating: L1 error of the order efficiencies"
set ylabel "L1 error against the quadrature reference"
plot "< grep 'BM_GratingErrorVsTime/integrator:0' wave.dat" using 2:4 with linespoints lw 2 pt 7 lc rgb "#0072b2" title "facet integral (1-4 directions a bin axis)", \
     "< grep 'BM_GratingErrorVsTime/integrator:3' wave.dat" using 2:4 with linespoints lw 2 pt 9 lc rgb "#009e73" title "per-order evaluator (1-4 directions)", \
     "< grep 'BM_GratingErrorVsTime/integrator:1' wave.dat" using 2:4 with linespoints lw 2 pt 5 lc rgb "#d55e00" title "Monte Carlo (30-10000 samples a bin)"
set title "Gaussian rough mirror: relative L2 error of the slice"
set ylabel "relative L2 error against facet, 4x4 directions a bin"
plot "< grep 'BM_RoughErrorVsTime/integrator:0' wave.dat" using 2:5 with linespoints lw 2 pt 7 lc rgb "#0072b2" title "facet integral (1-3 directions a bin axis)", \
     "< grep 'BM_RoughErrorVsTime/integrator:3' wave.dat" using 2:5 with linespoints lw 2 pt 9 lc rgb "#009e73" title "per-order evaluator (1-4 directions)", \
     "< grep 'BM_RoughErrorVsTime/integrator:1' wave.dat" using 2:5 with linespoints lw 2 pt 5 lc rgb "#d55e00" title "Monte Carlo (30-3000 samples a bin)"
set title "HEMISPHERES glass, 20 um, 64x64 bins, 555 nm"
set ylabel "relative L2 error against facet, 6x6 directions a bin"
plot "< grep 'BM_HemispheresErrorVsTime/integrator:0' wave.dat" using 2:5 with linespoints lw 2 pt 7 lc rgb "#0072b2" title "facet integral (1, 2, 4 directions a bin axis)", \
     "< grep 'BM_HemispheresErrorVsTime/integrator:3' wave.dat" using 2:5 with linespoints lw 2 pt 9 lc rgb "#009e73" title "per-order evaluator (1-8 directions)", \
     "< grep 'BM_HemispheresErrorVsTime/integrator:1' wave.dat" using 2:5 with linespoints lw 2 pt 5 lc rgb "#d55e00" title "Monte Carlo (100-10000 samples a bin)"
unset multiplot
