# Volume error against time for the bunny at 2560×1600, 18 µm layers
# (docs/benchmarks/dlp.dat, written by scripts/bench_report.py): the raster
# engine's 2D mode and K subslices (1..32) against its exact mode, and the ray
# engine's exact-in-z mode at n×n samples per pixel.
# Columns: name real_time layers layers_per_s volume_rel_error
set terminal pngcairo size 900,540 font "sans,11" noenhanced
set output "dlp_error_vs_time.png"
set title "dlp-slice, bunny at 2560x1600, 473 layers of 18 um: volume error vs time"
set xlabel "wall time of slicing and writing the SL1 archive (s)"
set ylabel "|sliced volume / CGAL volume - 1|"
set logscale y
set format y "1e%T"
set grid
set key inside right top
plot "< grep -E 'BM_Slice/0/1/' dlp.dat" using 2:(abs($5)) with linespoints lw 2 pt 7 lc rgb "#0072b2" title "raster, K = 1, 2, 4, 8, 16, 32 subslices", \
     "< grep -E 'BM_Slice/0/0/' dlp.dat" using 2:(abs($5)) with points pt 5 ps 1.5 lc rgb "#e69f00" title "raster, 2d (mid-layer)", \
     "< grep -E 'BM_Slice/0/2/' dlp.dat" using 2:(abs($5)) with points pt 9 ps 2 lc rgb "#009e73" title "raster, exact", \
     "< grep -E 'BM_Slice/1/2/' dlp.dat" using 2:(abs($5)) with linespoints lw 2 pt 13 lc rgb "#d55e00" title "ray, n x n samples (n = 1, 2, 4)"
