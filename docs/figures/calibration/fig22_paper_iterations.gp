set terminal pngcairo size 900,640 enhanced font 'sans,11'
set output 'fig22_paper_iterations.png'
set xlabel 'iteration'
set ylabel 'angle (deg)'
set grid
set key outside right top
set xtics 1
set format x '%.0f'
set title "Paper method (Fig. 20): accumulated installation angles"
plot 'fig22_paper_iterations.dat' index 0 using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#0072b2' title 'roll', \
     'fig22_paper_iterations.dat' index 1 using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#d55e00' title 'pitch', \
     'fig22_paper_iterations.dat' index 2 using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#009e73' title 'heading'
