set terminal pngcairo size 900,640 enhanced font 'sans,11'
set output 'bearing_vs_snr_pentagon_r0.15m.png'
set title 'Bearing error vs SNR, pentagon r0.15m (receiver noise; first target; MC: Monte Carlo through the real chain)'
set xlabel 'post-matched-filter SNR per element (dB)'
set ylabel 'rms bearing error (deg)'
set grid
set key outside right top
set logscale y
plot 'bearing_vs_snr_pentagon_r0.15m.dat' index 0 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 10-14kHz', \
     'bearing_vs_snr_pentagon_r0.15m.dat' index 1 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 10-14kHz (MC)', \
     'bearing_vs_snr_pentagon_r0.15m.dat' index 2 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 20-24kHz', \
     'bearing_vs_snr_pentagon_r0.15m.dat' index 3 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 20-24kHz (MC)', \
     'bearing_vs_snr_pentagon_r0.15m.dat' index 4 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 36-40kHz', \
     'bearing_vs_snr_pentagon_r0.15m.dat' index 5 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 36-40kHz (MC)', \
     'bearing_vs_snr_pentagon_r0.15m.dat' index 6 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 10-40kHz', \
     'bearing_vs_snr_pentagon_r0.15m.dat' index 7 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 10-40kHz (MC)'
