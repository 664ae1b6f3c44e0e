set terminal pngcairo size 900,640 enhanced font 'sans,11'
set output 'fig24_vertical.png'
set xlabel 'fix'
set ylabel 'up error (m)'
set grid
set key outside right top
set title "Transponder T1: vertical error (Fig. 24)"
plot 'fig24_vertical.dat' index 0 using 1:2 with points pt 7 ps 0.4 lc rgb '#0072b2' title 'before calibration', \
     'fig24_vertical.dat' index 1 using 1:2 with points pt 7 ps 0.4 lc rgb '#d55e00' title 'after (lsq)'
