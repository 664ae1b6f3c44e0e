set terminal pngcairo size 900,640 enhanced font 'sans,11'
set output 'plan_sigmas.png'
set title 'usbl plan: predicted 1-sigma of each installation angle'
set xlabel 'pattern (1 line, 2 cross, 3 circle, 4 star, 5 wander)'
set ylabel 'sigma (deg)'
set grid
set key outside right top
set xtics 1
set format x '%.0f'
set logscale y
plot 'plan_sigmas.dat' index 0 using 1:2 with linespoints pt 7 ps 0.6 title 'heading', \
     'plan_sigmas.dat' index 1 using 1:2 with linespoints pt 7 ps 0.6 title 'pitch', \
     'plan_sigmas.dat' index 2 using 1:2 with linespoints pt 7 ps 0.6 title 'roll'
