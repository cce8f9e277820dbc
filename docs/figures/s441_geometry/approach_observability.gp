# Observability of one snapshot of ranges along the approach line of §4.4.1, in both geometries
# (docs/scenarios.md, "Which geometry"). Data: approach_observability.csv, from `relsafe observability`.
# On the line itself (offset 0) the in-line layout has rank 1 (all four tags collinear), not plotted.
set terminal pngcairo size 900,400 font ",10"
set output "approach_observability.png"
set datafile separator ","
set multiplot layout 1,2
set logscale y
set xlabel "centre distance |p| [m]"
set grid
set key top left
set title "position CRLB of one snapshot (V = 0.0833 I)"
set ylabel "crlb_position [m]" noenhanced
plot "approach_observability.csv" using ($2==1 && $3>0 ? $1 : 1/0):9 with lines lw 2 title "in line (headings -pi/2, pi/2)", \
     "" using ($2==0 ? $1 : 1/0):9 with lines lw 2 title "across (headings 0, pi)"
set title "condition number of the information matrix"
set ylabel "lambda3 / lambda1"
plot "approach_observability.csv" using ($2==1 && $3>0 ? $1 : 1/0):7 with lines lw 2 title "in line", \
     "" using ($2==0 ? $1 : 1/0):7 with lines lw 2 title "across"
unset multiplot
