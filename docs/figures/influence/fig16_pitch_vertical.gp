set terminal pngcairo size 900,640 enhanced font 'sans,11'
set output 'fig16_pitch_vertical.png'
set xlabel 'horizontal distance L (m)'
set ylabel 'vertical error eps_z (m)'
set grid
set key outside right top
set title "Vertical error from pitch installation error (h = 100 m)"
plot 'fig16_pitch_vertical.dat' index 0 using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#0072b2' title '0.5 deg', \
     'fig16_pitch_vertical.dat' index 1 using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#d55e00' title '1 deg', \
     'fig16_pitch_vertical.dat' index 2 using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#009e73' title '2 deg'
