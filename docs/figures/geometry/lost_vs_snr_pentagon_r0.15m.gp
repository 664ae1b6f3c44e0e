set terminal pngcairo size 900,640 enhanced font 'sans,11'
set output 'lost_vs_snr_pentagon_r0.15m.png'
set title 'Fixes lost (ambiguous) or wrong vs SNR, pentagon r0.15m (front end''s decision margin)'
set xlabel 'post-matched-filter SNR per element (dB)'
set ylabel 'P(ambiguous or wrong)'
set grid
set key outside right top
set logscale y
plot 'lost_vs_snr_pentagon_r0.15m.dat' index 0 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 10-14kHz', \
     'lost_vs_snr_pentagon_r0.15m.dat' index 1 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 10-14kHz (MC)', \
     'lost_vs_snr_pentagon_r0.15m.dat' index 2 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 20-24kHz', \
     'lost_vs_snr_pentagon_r0.15m.dat' index 3 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 20-24kHz (MC)', \
     'lost_vs_snr_pentagon_r0.15m.dat' index 4 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 36-40kHz', \
     'lost_vs_snr_pentagon_r0.15m.dat' index 5 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 36-40kHz (MC)', \
     'lost_vs_snr_pentagon_r0.15m.dat' index 6 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 10-40kHz', \
     'lost_vs_snr_pentagon_r0.15m.dat' index 7 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 10-40kHz (MC)'
