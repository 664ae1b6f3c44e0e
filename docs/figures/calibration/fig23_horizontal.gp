set terminal pngcairo size 1400,640 enhanced font 'sans,11'
set output 'fig23_horizontal.png'
set xlabel 'east (m)'
set ylabel 'north (m)'
set grid
set key below horizontal
set multiplot layout 1,2
set title "Transponder T1: horizontal position about its reference (Fig. 23)"
set xrange [-3.14821:2.86655]
set yrange [-2.72764:2.50258]
set size ratio -1
plot 'fig23_horizontal.dat' index 0 using 1:2 with points pt 7 ps 0.4 lc rgb '#0072b2' title 'before calibration', \
     'fig23_horizontal.dat' index 1 using 1:2 with points pt 7 ps 0.4 lc rgb '#d55e00' title 'after (lsq)', \
     'fig23_horizontal.dat' index 2 using 1:2 with points pt 3 ps 3.5 lw 3 lc rgb '#000000' title 'transponder (survey)'
set title "after calibration, own scale"
set xrange [-0.106099:0.100828]
set yrange [-0.0887204:0.091216]
set size ratio -1
plot 'fig23_horizontal.dat' index 1 using 1:2 with points pt 7 ps 0.4 lc rgb '#d55e00' title 'after (lsq)', \
     'fig23_horizontal.dat' index 2 using 1:2 with points pt 3 ps 3.5 lw 3 lc rgb '#000000' title 'transponder (survey)'
unset multiplot
