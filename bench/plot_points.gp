# Median frame time against point count, one line per backend/layout (bench/run_series.sh).
# gnuplot -e "csv='points.csv'; png='points.png'" bench/plot_points.gp
set datafile separator ","
set terminal pngcairo size 900,600 noenhanced
set output png
set logscale xy
set xlabel "points"
set ylabel "median frame time (ms), 512x512 primary rays"
set key top left
set grid
# Columns: scene,primitives,backend,layout,build_ms,layout_bytes,median_ms,min_ms,max_ms,...
combos = system("tail -n +2 '".csv."' | cut -d, -f3,4 | sort -u | tr '\n' ' '")
plot for [c in combos] sprintf("< grep ',%s,' '%s'", c, csv) using 2:7:8:9 with yerrorlines title c
