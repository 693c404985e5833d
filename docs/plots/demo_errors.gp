# The demo's image errors against the reference renderer's ground truth, beside the order-3 error
# floor (a perfect order-3 irradiance per pixel) (docs/data/demo_errors.csv).
set terminal pngcairo size 640,360 font "DejaVu Sans,10"
set output "docs/images/demo_errors.png"
set datafile separator ","
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set ylabel "relative RMS error vs ground truth (%)"
set yrange [0:*]
set grid ytics
set title "Bunny lit by probe samples from the baked volume (scripts/main-job.sh)"
plot "< awk -F, 'NR>1 && $2>0 && $3==0 {print $2\",\"$4*100\",\"$6*100}' docs/data/demo_errors.csv" using 2:xtic(sprintf("%d sample(s)", $1)) title "no gradient", \
     "< awk -F, 'NR>1 && $2>0 && $3==1 {print $2\",\"$4*100}' docs/data/demo_errors.csv" using 2 title "with gradient (Annen04)", \
     "< awk -F, 'NR>1 && $2>0 && $3==0 {print $2\",\"$6*100}' docs/data/demo_errors.csv" using 2 title "order-3 error floor"
