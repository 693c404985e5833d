# Lookup error vs probe spacing near a spherical light (docs/data/volume_lookup_error.csv).
set terminal pngcairo size 640,400 font "DejaVu Sans,10"
set output "docs/images/volume_lookup_error.png"
set datafile separator ","
set logscale xy
set grid
set xlabel "probe spacing (light radius 0.3 at distance 0.8-1.7)"
set ylabel "relative RMS of the SH vs Monte Carlo truth"
set key bottom right
set title "Radiance-volume lookups with and without gradients"
f(m) = sprintf("< awk -F, '$3 == \"%s\"' docs/data/volume_lookup_error.csv", m)
plot f("nearest") using 2:4 with linespoints title "nearest probe", \
     f("nearest_gradient") using 2:4 with linespoints title "nearest probe + gradient", \
     f("trilinear") using 2:4 with linespoints title "trilinear", \
     f("trilinear_gradient_captures") using 2:4 with linespoints title "trilinear + half gradients (captures)", \
     f("trilinear_gradient_neighbours") using 2:4 with linespoints title "trilinear + half gradients (neighbours)", \
     f("trilinear_gradient_analytic") using 2:4 with linespoints title "trilinear + half gradients (analytic)"
