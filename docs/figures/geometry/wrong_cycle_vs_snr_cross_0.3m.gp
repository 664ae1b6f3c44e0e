set terminal pngcairo size 900,640 enhanced font 'sans,11'
set output 'wrong_cycle_vs_snr_cross_0.3m.png'
set xlabel 'post-matched-filter SNR per element (dB)'
set ylabel 'P(wrong cycle)'
set grid
set key outside right top
set logscale y
set format y '10^{%L}'
set title "Wrong-cycle probability vs SNR, cross 0.3m (best cycle candidate wrong; MC at margin 0)"
plot 'wrong_cycle_vs_snr_cross_0.3m.dat' index 0 using 1:2 with lines lw 2 lc rgb '#0072b2' title 'lfm 10-14kHz', \
     'wrong_cycle_vs_snr_cross_0.3m.dat' index 1 using 1:2 with linespoints dt 2 lw 1.5 pt 7 ps 0.8 lc rgb '#0072b2' title 'lfm 10-14kHz (MC)', \
     'wrong_cycle_vs_snr_cross_0.3m.dat' index 2 using 1:2 with lines lw 2 lc rgb '#d55e00' title 'lfm 20-24kHz', \
     'wrong_cycle_vs_snr_cross_0.3m.dat' index 3 using 1:2 with linespoints dt 2 lw 1.5 pt 7 ps 0.8 lc rgb '#d55e00' title 'lfm 20-24kHz (MC)', \
     'wrong_cycle_vs_snr_cross_0.3m.dat' index 4 using 1:2 with lines lw 2 lc rgb '#009e73' title 'lfm 36-40kHz', \
     'wrong_cycle_vs_snr_cross_0.3m.dat' index 5 using 1:2 with linespoints dt 2 lw 1.5 pt 7 ps 0.8 lc rgb '#009e73' title 'lfm 36-40kHz (MC)', \
     'wrong_cycle_vs_snr_cross_0.3m.dat' index 6 using 1:2 with lines lw 2 lc rgb '#cc79a7' title 'lfm 10-40kHz', \
     'wrong_cycle_vs_snr_cross_0.3m.dat' index 7 using 1:2 with linespoints dt 2 lw 1.5 pt 7 ps 0.8 lc rgb '#cc79a7' title 'lfm 10-40kHz (MC)'
