set terminal pngcairo size 1400,640 enhanced font 'sans,11'
set output 'fig23_horizontal_T2.png'
set xlabel 'east (m)'
set ylabel 'north (m)'
set grid
set key below horizontal
set multiplot layout 1,2
set title "Transponder T2: horizontal position about its reference (Fig. 23)"
set xrange [-3.19484:2.89387]
set yrange [-2.76549:2.52905]
set size ratio -1
plot 'fig23_horizontal_T2.dat' index 0 using 1:2 with points pt 7 ps 0.4 lc rgb '#0072b2' title 'before calibration', \
     'fig23_horizontal_T2.dat' index 1 using 1:2 with points pt 7 ps 0.4 lc rgb '#d55e00' title 'after (lsq)', \
     'fig23_horizontal_T2.dat' index 2 using 1:2 with points pt 3 ps 3.5 lw 3 lc rgb '#000000' title 'transponder (survey)'
set title "after calibration, own scale"
set xrange [-0.0847779:0.0900825]
set yrange [-0.0657437:0.0863088]
set size ratio -1
plot 'fig23_horizontal_T2.dat' index 1 using 1:2 with points pt 7 ps 0.4 lc rgb '#d55e00' title 'after (lsq)', \
     'fig23_horizontal_T2.dat' index 2 using 1:2 with points pt 3 ps 3.5 lw 3 lc rgb '#000000' title 'transponder (survey)'
unset multiplot
