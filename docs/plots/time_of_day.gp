# The time-of-day sequence of docs/relighting.md (docs/data/time_of_day.csv): the room drawn
# through the relit transfer volume against the reference at each of 24 sky turns, the order-3
# floor at every 6th, and the relit volume's difference to a full re-bake (right axis).
set terminal pngcairo size 640,400 font "DejaVu Sans,10"
set output "docs/images/time_of_day_error.png"
set datafile separator ","
set grid
set xlabel "sky turn (degrees)"
set ylabel "relative RMS against the reference (%)"
set y2label "relit vs re-bake (max relative difference)"
set logscale y2
set y2range [1e-8:1e-4]
set y2tics
set ytics nomirror
set yrange [0:8]
set key top center
set title "Time of day: one transfer bake relit at 24 sky turns"
plot "docs/data/time_of_day.csv" every ::1 using 2:(100*$5) with linespoints title "relit volume vs reference", \
     "< awk -F, 'NR > 1 && $6 != \"nan\"' docs/data/time_of_day.csv" using 2:(100*$6) with points pt 7 title "floor: perfect order-3 probes", \
     "docs/data/time_of_day.csv" every ::1 using 2:3 axes x1y2 with linespoints title "relit vs re-bake (right axis)"
