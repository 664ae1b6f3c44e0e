set terminal pngcairo size 900,640 enhanced font 'sans,11'
set output 'wrong_cycle_vs_snr_cross_0.3m.png'
set title 'Wrong-cycle probability vs SNR, cross 0.3m (best cycle candidate wrong; MC at margin 0)'
set xlabel 'post-matched-filter SNR per element (dB)'
set ylabel 'P(wrong cycle)'
set grid
set key outside right top
set logscale y
plot 'wrong_cycle_vs_snr_cross_0.3m.dat' index 0 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 20-24kHz', \
     'wrong_cycle_vs_snr_cross_0.3m.dat' index 1 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 20-24kHz (MC)'
